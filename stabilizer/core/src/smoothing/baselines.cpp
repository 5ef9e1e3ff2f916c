#include "dvs/core/smoothing/baselines.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace dvs::core::smoothing {

namespace {
// Relative rotation from a to b on the left (b = d ⊗ a), shortest arc.
Eigen::Vector3d left_delta(const Quat& a, const Quat& b) {
  return rotation_log(b * conjugate(a));
}
}  // namespace

Quat limit_deviation(const Quat& virt, const Quat& real, double max_rad) {
  if (max_rad <= 0.0) {
    return virt;
  }
  const Eigen::Vector3d d = left_delta(real, virt);
  const double angle = d.norm();
  if (angle <= max_rad) {
    return virt;
  }
  return normalized(rotation_exp(d * (max_rad / angle)) * real);
}

CausalExponentialSmoother::CausalExponentialSmoother(ExponentialOptions options)
    : options_(options) {
  if (options.time_constant_ns <= 0 || options.step_ns <= 0 || options.lookahead_ns < 0) {
    throw std::invalid_argument(
        "exponential smoothing needs a positive time constant and step and a non-negative "
        "look-ahead");
  }
  alpha_ = 1.0 - std::exp(-static_cast<double>(options.step_ns) /
                          static_cast<double>(options.time_constant_ns));
}

Quat CausalExponentialSmoother::next(const OrientationFn& real, TimeNs frame_time_ns) {
  if (started_ && frame_time_ns <= last_frame_) {
    throw std::invalid_argument("exponential smoothing: frame time " +
                                std::to_string(frame_time_ns) + " does not follow " +
                                std::to_string(last_frame_));
  }
  const TimeNs horizon = frame_time_ns + options_.lookahead_ns;
  if (!started_) {
    // Start at rest on the real pose of the first frame, as if the camera had been still before.
    filter_time_ = frame_time_ns;
    state_ = real(filter_time_);
    started_ = true;
  }
  while (filter_time_ + options_.step_ns <= horizon) {
    filter_time_ += options_.step_ns;
    const Quat r = real(filter_time_);
    state_ = normalized(rotation_exp(alpha_ * left_delta(state_, r)) * state_);
  }
  last_frame_ = frame_time_ns;
  return limit_deviation(state_, real(frame_time_ns), options_.max_deviation_rad);
}

namespace {
// Whole sampling steps from `from` to `to`, for to >= from (the difference taken unsigned: the
// span's ends may be the integer limits).
long whole_steps(TimeNs from, TimeNs to, TimeNs step) {
  const auto d = static_cast<std::uint64_t>(to) - static_cast<std::uint64_t>(from);
  return static_cast<long>(std::min<std::uint64_t>(d / static_cast<std::uint64_t>(step),
                                                   std::numeric_limits<long>::max() / 2));
}
}  // namespace

Quat gaussian_smoothed(const OrientationFn& real, TimeNs frame_time_ns,
                       const GaussianOptions& options, const DataSpan& data) {
  if (options.sigma_ns <= 0 || options.step_ns <= 0 || !(options.window_sigmas > 0.0)) {
    throw std::invalid_argument("Gaussian smoothing needs a positive sigma, step and window");
  }
  const Quat centre = real(frame_time_ns);
  const double sigma = static_cast<double>(options.sigma_ns);
  const TimeNs step = options.step_ns;
  const auto half = static_cast<long>(options.window_sigmas * sigma / static_cast<double>(step));
  const long ahead = options.max_future_ns < 0
                         ? half
                         : std::min(half, static_cast<long>(options.max_future_ns / step));
  // At an end of the log the window keeps only the samples the data has: the look-ahead (at the
  // end) or the history (at the start) shrinks to what is left, step by step as the frames near
  // the end, and the weights are those of the samples kept (renormalized; the local linear fit
  // over an uneven window has no lag). So the path has no jump where the shrinking begins (there
  // it drops one sample of weight exp(-window_sigmas^2 / 2)), and a frame near the end is the
  // online Gaussian at the look-ahead that is left. Reading the held poses past the end instead
  // would bend the fit toward a camera that stopped. The frame's own pose (j = 0) always counts.
  long lo = -half;
  long hi = ahead;
  if (frame_time_ns < data.first) {
    lo = whole_steps(frame_time_ns, data.first - 1, step) + 1;  // the first step inside
  } else if (data.first != std::numeric_limits<TimeNs>::min()) {
    lo = std::max(lo, -whole_steps(data.first, frame_time_ns, step));
  }
  if (frame_time_ns > data.last) {
    hi = -(whole_steps(data.last + 1, frame_time_ns, step) + 1);  // the last step inside
  } else if (data.last != std::numeric_limits<TimeNs>::max()) {
    hi = std::min(hi, whole_steps(frame_time_ns, data.last, step));
  }
  // Weighted sums of 1, dt, dt^2 and of x, dt·x (dt in steps) for the local linear fit.
  double s0 = 0.0, s1 = 0.0, s2 = 0.0;
  Eigen::Vector3d x0 = Eigen::Vector3d::Zero(), x1 = Eigen::Vector3d::Zero();
  for (long j = std::min(lo, 0L); j <= std::max(hi, 0L); ++j) {
    if (j != 0 && (j < lo || j > hi)) {
      continue;
    }
    const double dt = static_cast<double>(j * step);
    const double w = std::exp(-0.5 * dt * dt / (sigma * sigma));
    const Eigen::Vector3d x = left_delta(centre, real(frame_time_ns + j * step));
    const double d = static_cast<double>(j);
    s0 += w;
    s1 += w * d;
    s2 += w * d * d;
    x0 += w * x;
    x1 += w * d * x;
  }
  const double det = s0 * s2 - s1 * s1;
  const bool symmetric = lo == -half && hi == half;
  // One sample (the frame's own, outside the data) leaves nothing to fit: the pose itself.
  const Eigen::Vector3d mean = symmetric || !(det > 1e-12 * s0 * s2)
                                   ? Eigen::Vector3d(x0 / s0)
                                   : Eigen::Vector3d((s2 * x0 - s1 * x1) / det);
  const Quat v = normalized(rotation_exp(mean) * centre);
  return limit_deviation(v, centre, options.max_deviation_rad);
}

PosePath causal_exponential_path(const OrientationFn& real, const std::vector<TimeNs>& frame_times,
                                 const ExponentialOptions& options) {
  CausalExponentialSmoother smoother(options);
  PosePath out;
  for (const TimeNs t : frame_times) {
    out.push_back(t, smoother.next(real, t));
  }
  return out;
}

PosePath offline_gaussian_path(const OrientationFn& real, const std::vector<TimeNs>& frame_times,
                               const GaussianOptions& options) {
  PosePath out;
  for (const TimeNs t : frame_times) {
    out.push_back(t, gaussian_smoothed(real, t, options));
  }
  return out;
}

}  // namespace dvs::core::smoothing
