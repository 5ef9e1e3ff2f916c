#pragma once

// Integer-only gyro integration and orientation lookup (docs/architecture.md §3, §4.1): the same
// convention as gyro_integration.hpp — ω_i applies over (t_{i−1}, t_i], q_i = normalize(Δq* ⊗
// q_{i−1}) — with Q2.30 quaternions. <cstdint>-level only; compiled with -mgeneral-regs-only on
// aarch64.

#include <cstdint>
#include <span>

#include "dvs/core/fixed/fixed_quat.hpp"

namespace dvs::core::fx {

using TimeNs = std::int64_t;  // the same type as dvs::core::TimeNs

// Angular rate per axis in Q7.25 rad/s: range ±64 rad/s (3667 °/s, above any phone gyro's
// full scale), resolution 3.0e−8 rad/s.
inline constexpr int kRateFracBits = 25;

struct GyroSampleQ {
  TimeNs t_ns = 0;
  std::int32_t wx = 0;
  std::int32_t wy = 0;
  std::int32_t wz = 0;
};

struct TimedQuatQ30 {
  TimeNs t_ns = 0;
  QuatQ30 q;
};

// Longest interval one step accepts: 2^32 ns ≈ 4.3 s (longer gaps are the reader's business).
inline constexpr TimeNs kMaxStepNs = TimeNs{1} << 32;

// A unit quaternion at 2^60 scale (Q3.60 per component), the exact-ish Δq before rounding.
struct QuatQ60 {
  std::int64_t x = 0;
  std::int64_t y = 0;
  std::int64_t z = 0;
  std::int64_t w = std::int64_t{1} << 60;
};

// Δq = (sin(|h|)·ĥ, cos(|h|)) for the half-angle vector h = ω·dt/2, computed from ω (Q7.25) and
// dt (ns) entirely in integers:
//  - h in Q.60 rad via one 128-bit rounded division of dt by 10^9;
//  - if |h| > 1 rad it is halved k times and the result squared back k times (exact identity);
//  - sin(a)/a and cos(a) as Taylor polynomials in u = a² = |h|² (no square root) to the
//    u^8 / 17! and u^8 / 16! terms, Horner in Q.60: truncation < 1/19! ≈ 8e−18 and
//    < 1/18! ≈ 1.6e−16 for |h| <= 1; rounding adds ~10 LSB of 2^−60 (≈ 1e−17).
// So Δq is correct to about 2e−16 per component, far below the Q2.30 step (9.3e−10).
QuatQ60 delta_quat_q60(std::int32_t wx, std::int32_t wy, std::int32_t wz, TimeNs dt_ns);

enum class FixedStepStatus : std::uint8_t {
  kOk,
  kFirstSample,        // started the clock at this sample (q = initial)
  kNonIncreasingTime,  // refused, state unchanged
  kStepTooLong,        // dt > kMaxStepNs: refused, state unchanged
};

struct FixedIntegratorOptions {
  // Δq is rounded to Q2.30 before the 64-bit product. With error feedback the rounding residual
  // of each component is carried into the next step's Δq (first-order noise shaping), so the
  // quantization of a constant Δq cannot add up over a minute; without it, a constant rate
  // accumulates up to ~60 000 · 2 · 4.7e−10 rad. See the tests for measured figures.
  bool error_feedback = true;
};

class FixedGyroIntegrator {
 public:
  explicit FixedGyroIntegrator(const QuatQ30& initial = {}, FixedIntegratorOptions options = {})
      : initial_(initial), options_(options) {}

  FixedStepStatus push(const GyroSampleQ& sample);

  bool started() const { return started_; }
  const TimedQuatQ30& last() const { return last_; }

 private:
  QuatQ30 initial_;
  FixedIntegratorOptions options_;
  TimedQuatQ30 last_;
  bool started_ = false;
  std::int64_t residual_[4] = {0, 0, 0, 0};  // Q.60 rounding carry of Δq (x, y, z, w)
};

// Integrates `samples` into `out` (same size). Stops at the first refused sample and returns its
// status with *failed_index set (when given); kOk when all were integrated.
FixedStepStatus integrate_gyro_fixed(std::span<const GyroSampleQ> samples,
                                     std::span<TimedQuatQ30> out,
                                     std::uint64_t* failed_index = nullptr,
                                     const QuatQ30& initial = {},
                                     FixedIntegratorOptions options = {});

enum class FixedLookupStatus : std::uint8_t { kInside, kClampedBefore, kClampedAfter, kEmpty };

struct FixedPoseLookup {
  QuatQ30 q;
  FixedLookupStatus status = FixedLookupStatus::kEmpty;
};

// Fixed-point nlerp between the samples around t (strictly increasing t_ns), clamped and flagged
// outside them; kEmpty for none. The fraction u = (t − t_a)/(t_b − t_a) is rounded to Q2.30.
FixedPoseLookup orientation_at_fixed(std::span<const TimedQuatQ30> samples, TimeNs t);

// Fixed-point linear interpolation of OIS offsets (Q20.12 pixels, see fixed_mesh.hpp).
struct OisSampleQ {
  TimeNs t_ns = 0;
  std::int32_t ox = 0;
  std::int32_t oy = 0;
};
struct FixedOisLookup {
  std::int32_t ox = 0;
  std::int32_t oy = 0;
  FixedLookupStatus status = FixedLookupStatus::kEmpty;
};
FixedOisLookup ois_at_fixed(std::span<const OisSampleQ> samples, TimeNs t);

}  // namespace dvs::core::fx
