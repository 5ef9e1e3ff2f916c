#pragma once

// Fixed-point quaternions for the integer-only path (docs/architecture.md §3). This header and the
// sources that implement it use nothing beyond <cstdint>-level facilities, so that they compile
// with -mgeneral-regs-only (the aarch64 build does this, which proves there is no floating point).

#include <cstdint>

namespace dvs::core::fx {

// Q2.30: value = raw / 2^30, range [−2, 2), resolution 9.3e−10.
inline constexpr int kQuatFracBits = 30;
inline constexpr std::int32_t kOne = std::int32_t{1} << kQuatFracBits;

// (x, y, z, w), Hamilton product, same conventions as dvs::core::Quat. Default: identity.
struct QuatQ30 {
  std::int32_t x = 0;
  std::int32_t y = 0;
  std::int32_t z = 0;
  std::int32_t w = kOne;
};

// 3×3 rotation matrix in Q2.30, row-major.
struct Mat3Q30 {
  std::int32_t m[9] = {};
};

// Rounded shift of a 64-bit product back to Q2.30: (v + 2^29) >> 30 (round half up; a truncating
// shift would bias every step by half an LSB and drift over a minute of integration).
constexpr std::int64_t round_shift30(std::int64_t v) {
  return (v + (std::int64_t{1} << 29)) >> 30;
}

// Clamp to int32; sets *saturated (if given) when clamping changed the value.
constexpr std::int32_t saturate32(std::int64_t v, bool* saturated) {
  if (v > INT32_MAX || v < INT32_MIN) {
    if (saturated != nullptr) {
      *saturated = true;
    }
    return v > INT32_MAX ? INT32_MAX : INT32_MIN;
  }
  return static_cast<std::int32_t>(v);
}

// Hamilton product p ⊗ q: each component is the sum of four exact 64-bit products, rounded once.
// A component outside Q2.30 (only possible when |p|·|q| >= 2) saturates and sets *saturated.
QuatQ30 mul(const QuatQ30& p, const QuatQ30& q, bool* saturated = nullptr);

// (−x, −y, −z, w); −(−2) saturates to 2 − 2^−30 and sets *saturated.
QuatQ30 conjugate(const QuatQ30& q, bool* saturated = nullptr);

// q·q as Q4.60 in a 64-bit unsigned: exact, except that the one input (−2, −2, −2, −2), whose
// square norm 2^64 does not fit, saturates to UINT64_MAX.
std::uint64_t norm_squared_q60(const QuatQ30& q);

// Signed dot product a·b in Q4.60 (exact for |a|, |b| <= 2, i.e. every unit-ish quaternion;
// saturates at the int64 limits otherwise).
std::int64_t dot_q60(const QuatQ30& a, const QuatQ30& b);

enum class NormalizeStatus : std::uint8_t {
  kOk,
  kDegenerate,  // |q| < 2^−15: refused, q left unchanged (no direction to keep)
};

// Scales q to unit length with an integer Newton iteration for 1/√(q·q), y ← y·(3 − n·y²)/2,
// run in Q.60 on the norm brought into [0.5, 2) by an even power of two and seeded with the
// tangent 1.5 − 0.5·n (one step near unit length, at most 6 from anywhere). Components are then
// rounded to Q2.30: the result's norm is 1 within about 2^−30.
NormalizeStatus normalize(QuatQ30& q);

// 1/√n for n in Q.60 (n >= 2^30, i.e. >= 2^−30); returns the result as mantissa·2^−60·2^−shift
// (mantissa in Q.60 in [2^59.5, 2^60.5], shift an integer): exposed for the tests.
struct InvSqrt {
  std::int64_t mantissa_q60 = 0;
  int shift = 0;
  int iterations = 0;
};
InvSqrt inv_sqrt_q60(std::uint64_t n_q60);

// Normalized linear interpolation on the shortest arc (b negated when a·b < 0).
// u in Q2.30, 0 → a, 2^30 → b; values outside [0, 2^30] are clamped. Result normalized; returns
// a unchanged if the blend is degenerate (|blend| < 2^−15, impossible for unit inputs).
QuatQ30 nlerp(const QuatQ30& a, const QuatQ30& b, std::int32_t u_q30);

// Rotation matrix of a unit q (entries in Q2.30, exact to 1 LSB for unit input).
Mat3Q30 to_rotation_matrix(const QuatQ30& q);

}  // namespace dvs::core::fx
