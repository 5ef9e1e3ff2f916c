// Integer-only: compiled with -mgeneral-regs-only on aarch64. Include nothing that brings in
// floating point.
#include "dvs/core/fixed/fixed_quat.hpp"

#include "fixed_int128.hpp"

namespace dvs::core::fx {
namespace {

constexpr std::int64_t kOneQ60 = std::int64_t{1} << 60;

std::int32_t saturate_q30(int128 sum_q60, bool* saturated) {
  const int128 r = (sum_q60 + (int128{1} << 29)) >> 30;
  if (r > INT32_MAX || r < INT32_MIN) {
    if (saturated != nullptr) {
      *saturated = true;
    }
    return r > INT32_MAX ? INT32_MAX : INT32_MIN;
  }
  return static_cast<std::int32_t>(r);
}

std::int64_t p64(std::int32_t a, std::int32_t b) {
  return static_cast<std::int64_t>(a) * static_cast<std::int64_t>(b);
}

std::int32_t negate_saturating(std::int32_t v, bool* saturated) {
  return saturate32(-static_cast<std::int64_t>(v), saturated);
}

// One Newton step for y ≈ 1/√m, everything Q.60.
std::int64_t newton_step(std::int64_t y, std::int64_t m) {
  const auto y2 = static_cast<std::int64_t>(round_shift(int128{y} * y, 60));
  const auto my2 = static_cast<std::int64_t>(round_shift(int128{m} * y2, 60));
  return static_cast<std::int64_t>(round_shift(int128{y} * (3 * kOneQ60 - my2), 61));
}

}  // namespace

QuatQ30 mul(const QuatQ30& p, const QuatQ30& q, bool* saturated) {
  // Each product fits int64 (|a|, |b| <= 2^31); their sum of four may not, so it is taken in
  // 128 bits and rounded once.
  const int128 x = int128{p64(p.w, q.x)} + p64(p.x, q.w) + p64(p.y, q.z) - p64(p.z, q.y);
  const int128 y = int128{p64(p.w, q.y)} - p64(p.x, q.z) + p64(p.y, q.w) + p64(p.z, q.x);
  const int128 z = int128{p64(p.w, q.z)} + p64(p.x, q.y) - p64(p.y, q.x) + p64(p.z, q.w);
  const int128 w = int128{p64(p.w, q.w)} - p64(p.x, q.x) - p64(p.y, q.y) - p64(p.z, q.z);
  return {saturate_q30(x, saturated), saturate_q30(y, saturated), saturate_q30(z, saturated),
          saturate_q30(w, saturated)};
}

QuatQ30 conjugate(const QuatQ30& q, bool* saturated) {
  return {negate_saturating(q.x, saturated), negate_saturating(q.y, saturated),
          negate_saturating(q.z, saturated), q.w};
}

std::uint64_t norm_squared_q60(const QuatQ30& q) {
  const uint128 n = static_cast<uint128>(p64(q.x, q.x)) + static_cast<uint128>(p64(q.y, q.y)) +
                    static_cast<uint128>(p64(q.z, q.z)) + static_cast<uint128>(p64(q.w, q.w));
  return n > UINT64_MAX ? UINT64_MAX : static_cast<std::uint64_t>(n);
}

std::int64_t dot_q60(const QuatQ30& a, const QuatQ30& b) {
  const int128 d = int128{p64(a.x, b.x)} + p64(a.y, b.y) + p64(a.z, b.z) + p64(a.w, b.w);
  if (d > INT64_MAX) {
    return INT64_MAX;
  }
  if (d < INT64_MIN) {
    return INT64_MIN;
  }
  return static_cast<std::int64_t>(d);
}

InvSqrt inv_sqrt_q60(std::uint64_t n_q60) {
  // Bring n into [0.5, 2) by an even power of two: n = m·2^(2k), so 1/√n = (1/√m)·2^−k.
  InvSqrt r;
  std::uint64_t m = n_q60;
  int k = 0;
  while (m >= (std::uint64_t{1} << 61)) {  // m >= 2
    m >>= 2;                               // loses at most the two lowest bits of 2^60 precision
    ++k;
  }
  while (m < (std::uint64_t{1} << 59)) {  // m < 0.5
    m <<= 2;
    --k;
  }
  const auto mm = static_cast<std::int64_t>(m);
  std::int64_t y = (3 * kOneQ60 - mm) >> 1;  // tangent of 1/√m at m = 1
  for (int it = 0; it < 8; ++it) {
    const std::int64_t next = newton_step(y, mm);
    const std::int64_t change = next > y ? next - y : y - next;
    y = next;
    r.iterations = it + 1;
    if (change <= 1) {
      break;
    }
  }
  r.mantissa_q60 = y;
  r.shift = k;
  return r;
}

NormalizeStatus normalize(QuatQ30& q) {
  const std::uint64_t n = norm_squared_q60(q);
  if (n < (std::uint64_t{1} << 30)) {  // |q|² < 2^−30
    return NormalizeStatus::kDegenerate;
  }
  const InvSqrt inv = inv_sqrt_q60(n);
  // component·mantissa is Q.90; the result wants Q.30 scaled by 2^−shift.
  const int s = 60 + inv.shift;
  auto scale = [&](std::int32_t c) {
    return saturate32(static_cast<std::int64_t>(round_shift(int128{c} * inv.mantissa_q60, s)),
                      nullptr);
  };
  q = {scale(q.x), scale(q.y), scale(q.z), scale(q.w)};
  return NormalizeStatus::kOk;
}

QuatQ30 nlerp(const QuatQ30& a, const QuatQ30& b, std::int32_t u_q30) {
  const std::int64_t u = u_q30 < 0 ? 0 : (u_q30 > kOne ? kOne : u_q30);
  const std::int64_t v = kOne - u;
  QuatQ30 bb = b;
  if (dot_q60(a, b) < 0) {
    bb = {negate_saturating(b.x, nullptr), negate_saturating(b.y, nullptr),
          negate_saturating(b.z, nullptr), negate_saturating(b.w, nullptr)};
  }
  // v·a + u·b: each term <= 2^30·2^31, the sum < 2^62: exact in int64, then rounded.
  auto blend = [&](std::int32_t ca, std::int32_t cb) {
    return saturate32(round_shift30(v * ca + u * cb), nullptr);
  };
  QuatQ30 q{blend(a.x, bb.x), blend(a.y, bb.y), blend(a.z, bb.z), blend(a.w, bb.w)};
  if (normalize(q) != NormalizeStatus::kOk) {
    return a;
  }
  return q;
}

Mat3Q30 to_rotation_matrix(const QuatQ30& q) {
  const std::int64_t xx = p64(q.x, q.x), yy = p64(q.y, q.y), zz = p64(q.z, q.z);
  const std::int64_t xy = p64(q.x, q.y), xz = p64(q.x, q.z), yz = p64(q.y, q.z);
  const std::int64_t wx = p64(q.w, q.x), wy = p64(q.w, q.y), wz = p64(q.w, q.z);
  auto entry = [](int128 v_q60) { return saturate_q30(v_q60, nullptr); };
  const int128 one = int128{1} << 60;
  Mat3Q30 r;
  r.m[0] = entry(one - 2 * (int128{yy} + zz));
  r.m[1] = entry(2 * (int128{xy} - wz));
  r.m[2] = entry(2 * (int128{xz} + wy));
  r.m[3] = entry(2 * (int128{xy} + wz));
  r.m[4] = entry(one - 2 * (int128{xx} + zz));
  r.m[5] = entry(2 * (int128{yz} - wx));
  r.m[6] = entry(2 * (int128{xz} - wy));
  r.m[7] = entry(2 * (int128{yz} + wx));
  r.m[8] = entry(one - 2 * (int128{xx} + yy));
  return r;
}

}  // namespace dvs::core::fx
