// Integer-only: compiled with -mgeneral-regs-only on aarch64. Include nothing that brings in
// floating point.
#include "dvs/core/fixed/fixed_gyro_integration.hpp"

#include "fixed_int128.hpp"

namespace dvs::core::fx {
namespace {

constexpr std::int64_t kOneQ60 = std::int64_t{1} << 60;

constexpr std::int64_t inverse_factorial_q60(int n) {
  std::int64_t f = 1;
  for (int i = 2; i <= n; ++i) {
    f *= i;
  }
  return static_cast<std::int64_t>((int128{1} << 60) / f + ((int128{1} << 60) % f >= f / 2));
}

constexpr int kTerms = 9;  // u^0 … u^8
// sin(a)/a = Σ (−u)^n / (2n+1)!,  cos(a) = Σ (−u)^n / (2n)!,  u = a².
constexpr std::int64_t kSincCoeff[kTerms] = {
    inverse_factorial_q60(1),  inverse_factorial_q60(3),  inverse_factorial_q60(5),
    inverse_factorial_q60(7),  inverse_factorial_q60(9),  inverse_factorial_q60(11),
    inverse_factorial_q60(13), inverse_factorial_q60(15), inverse_factorial_q60(17)};
constexpr std::int64_t kCosCoeff[kTerms] = {
    inverse_factorial_q60(0),  inverse_factorial_q60(2),  inverse_factorial_q60(4),
    inverse_factorial_q60(6),  inverse_factorial_q60(8),  inverse_factorial_q60(10),
    inverse_factorial_q60(12), inverse_factorial_q60(14), inverse_factorial_q60(16)};

// c_0 − u·(c_1 − u·(c_2 − …)) in Q.60, for 0 <= u <= 1.
std::int64_t alternating_horner(const std::int64_t (&c)[kTerms], std::int64_t u) {
  std::int64_t p = c[kTerms - 1];
  for (int n = kTerms - 2; n >= 0; --n) {
    p = c[n] - static_cast<std::int64_t>(round_shift(int128{u} * p, 60));
  }
  return p;
}

int128 abs128(int128 v) {
  return v < 0 ? -v : v;
}

}  // namespace

QuatQ60 delta_quat_q60(std::int32_t wx, std::int32_t wy, std::int32_t wz, TimeNs dt_ns) {
  // dt in seconds, Q.60 (dt <= 2^32 ns keeps it below 2^63).
  const int128 dt_s = round_div(int128{dt_ns} << 60, 1'000'000'000);
  // Half-angle vector h = ω·dt/2 in Q.60: Q.25 · Q.60 >> 25, and one more bit for the half.
  int128 h[3] = {round_shift(int128{wx} * dt_s, kRateFracBits + 1),
                 round_shift(int128{wy} * dt_s, kRateFracBits + 1),
                 round_shift(int128{wz} * dt_s, kRateFracBits + 1)};
  // Keep |h| <= 1 rad for the polynomials: halve now, square the quaternion back afterwards.
  int halvings = 0;
  auto halve = [&] {
    for (int128& c : h) {
      c = round_shift(c, 1);
    }
    ++halvings;
  };
  while (abs128(h[0]) > kOneQ60 || abs128(h[1]) > kOneQ60 || abs128(h[2]) > kOneQ60) {
    halve();
  }
  auto squared_norm = [&] { return round_shift(h[0] * h[0] + h[1] * h[1] + h[2] * h[2], 60); };
  int128 u = squared_norm();
  while (u > kOneQ60) {
    halve();
    u = squared_norm();
  }
  const std::int64_t sinc = alternating_horner(kSincCoeff, static_cast<std::int64_t>(u));
  const std::int64_t cosine = alternating_horner(kCosCoeff, static_cast<std::int64_t>(u));
  QuatQ60 d{static_cast<std::int64_t>(round_shift(h[0] * sinc, 60)),
            static_cast<std::int64_t>(round_shift(h[1] * sinc, 60)),
            static_cast<std::int64_t>(round_shift(h[2] * sinc, 60)), cosine};
  // (v, w)² = (2wv, w² − v·v): the rotation by twice the angle about the same axis.
  for (int k = 0; k < halvings; ++k) {
    const int128 w2 = int128{d.w} * d.w - int128{d.x} * d.x - int128{d.y} * d.y - int128{d.z} * d.z;
    d.x = static_cast<std::int64_t>(round_shift(2 * int128{d.w} * d.x, 60));
    d.y = static_cast<std::int64_t>(round_shift(2 * int128{d.w} * d.y, 60));
    d.z = static_cast<std::int64_t>(round_shift(2 * int128{d.w} * d.z, 60));
    d.w = static_cast<std::int64_t>(round_shift(w2, 60));
  }
  return d;
}

FixedStepStatus FixedGyroIntegrator::push(const GyroSampleQ& sample) {
  if (!started_) {
    started_ = true;
    last_ = {sample.t_ns, initial_};
    return FixedStepStatus::kFirstSample;
  }
  if (sample.t_ns <= last_.t_ns) {
    return FixedStepStatus::kNonIncreasingTime;
  }
  // Written so that the subtraction cannot overflow: t > last here.
  const auto dt = static_cast<std::uint64_t>(sample.t_ns) - static_cast<std::uint64_t>(last_.t_ns);
  if (dt > static_cast<std::uint64_t>(kMaxStepNs)) {
    return FixedStepStatus::kStepTooLong;
  }
  const QuatQ60 d = delta_quat_q60(sample.wx, sample.wy, sample.wz, static_cast<TimeNs>(dt));
  const std::int64_t exact[4] = {d.x, d.y, d.z, d.w};
  std::int32_t rounded[4];
  for (int c = 0; c < 4; ++c) {
    const std::int64_t target = exact[c] + (options_.error_feedback ? residual_[c] : 0);
    const std::int64_t r = round_shift30(target);
    residual_[c] = target - (r << 30);
    rounded[c] = saturate32(r, nullptr);
  }
  // World→camera takes the conjugate of the camera's own turn (gyro_integration.hpp). The vector
  // part is at most 2^30 in magnitude, so negating it cannot overflow.
  QuatQ30 q = mul({-rounded[0], -rounded[1], -rounded[2], rounded[3]}, last_.q);
  normalize(q);  // cannot be degenerate: both factors are unit to within 2^−29
  last_ = {sample.t_ns, q};
  return FixedStepStatus::kOk;
}

FixedStepStatus integrate_gyro_fixed(std::span<const GyroSampleQ> samples,
                                     std::span<TimedQuatQ30> out, std::uint64_t* failed_index,
                                     const QuatQ30& initial, FixedIntegratorOptions options) {
  FixedGyroIntegrator integrator(initial, options);
  const std::size_t n = samples.size() < out.size() ? samples.size() : out.size();
  for (std::size_t i = 0; i < n; ++i) {
    const FixedStepStatus s = integrator.push(samples[i]);
    if (s != FixedStepStatus::kOk && s != FixedStepStatus::kFirstSample) {
      if (failed_index != nullptr) {
        *failed_index = i;
      }
      return s;
    }
    out[i] = integrator.last();
  }
  return FixedStepStatus::kOk;
}

namespace {

// Index of the last sample with t_ns <= t; samples non-empty and samples[0].t_ns <= t.
template <typename T>
std::size_t floor_index(std::span<const T> samples, TimeNs t) {
  std::size_t lo = 0;
  std::size_t hi = samples.size();
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (samples[mid].t_ns <= t) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

}  // namespace

FixedPoseLookup orientation_at_fixed(std::span<const TimedQuatQ30> samples, TimeNs t) {
  if (samples.empty()) {
    return {};
  }
  if (t < samples.front().t_ns) {
    return {samples.front().q, FixedLookupStatus::kClampedBefore};
  }
  if (t > samples.back().t_ns) {
    return {samples.back().q, FixedLookupStatus::kClampedAfter};
  }
  const std::size_t k = floor_index(samples, t);
  const TimedQuatQ30& a = samples[k];
  if (a.t_ns == t || k + 1 == samples.size()) {
    return {a.q, FixedLookupStatus::kInside};
  }
  const TimedQuatQ30& b = samples[k + 1];
  const auto u = static_cast<std::int32_t>(
      round_div(int128{t - a.t_ns} << kQuatFracBits, int128{b.t_ns} - a.t_ns));
  return {nlerp(a.q, b.q, u), FixedLookupStatus::kInside};
}

FixedOisLookup ois_at_fixed(std::span<const OisSampleQ> samples, TimeNs t) {
  if (samples.empty()) {
    return {};
  }
  if (t < samples.front().t_ns) {
    return {samples.front().ox, samples.front().oy, FixedLookupStatus::kClampedBefore};
  }
  if (t > samples.back().t_ns) {
    return {samples.back().ox, samples.back().oy, FixedLookupStatus::kClampedAfter};
  }
  const std::size_t k = floor_index(samples, t);
  const OisSampleQ& a = samples[k];
  if (a.t_ns == t || k + 1 == samples.size()) {
    return {a.ox, a.oy, FixedLookupStatus::kInside};
  }
  const OisSampleQ& b = samples[k + 1];
  const int128 num = int128{t} - a.t_ns;
  const int128 den = int128{b.t_ns} - a.t_ns;
  auto lerp = [&](std::int32_t va, std::int32_t vb) {
    return static_cast<std::int32_t>(va + round_div((int128{vb} - va) * num, den));
  };
  return {lerp(a.ox, b.ox), lerp(a.oy, b.oy), FixedLookupStatus::kInside};
}

}  // namespace dvs::core::fx
