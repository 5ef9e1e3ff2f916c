#pragma once

#include <functional>
#include <vector>

#include "dvs/core/motion/pose_lookup.hpp"
#include "dvs/core/quaternion.hpp"
#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/core/smoothing/pose_path.hpp"

namespace dvs::core::smoothing {

// The real (gyro) camera orientation at any time, world->camera. Stabilizers hand in their own
// interpolation over the integrated gyro log.
using OrientationFn = std::function<Quat(TimeNs)>;

// Both baselines keep the virtual camera within max_deviation_rad of the real one at the frame
// time (0 = unlimited): the classic EIS guard that keeps the crop window inside the frame.
struct ExponentialOptions {
  TimeNs time_constant_ns = 400'000'000;
  // The filter runs up to frame time + look-ahead (the same 400 ms the learned model sees). A
  // first-order filter lags a ramp by exactly its time constant, so a look-ahead equal to the
  // time constant centres the smoothed path on the frame time.
  TimeNs lookahead_ns = 400'000'000;
  TimeNs step_ns = 5'000'000;  // filter update period
  double max_deviation_rad = 0.0;
};

// Classic EIS: a first-order (exponential) filter on the orientation, v <- slerp(v, r(t), a) with
// a = 1 - exp(-step / tau), run causally over the real path up to T + look-ahead. Online: call
// next() with increasing frame times; it only evaluates the real path up to T + look-ahead.
class CausalExponentialSmoother {
 public:
  explicit CausalExponentialSmoother(ExponentialOptions options = {});
  // Virtual orientation for a frame at time t (strictly increasing between calls).
  Quat next(const OrientationFn& real, TimeNs frame_time_ns);

 private:
  ExponentialOptions options_;
  double alpha_;
  bool started_ = false;
  TimeNs filter_time_ = 0;
  TimeNs last_frame_ = 0;
  Quat state_;
};

struct GaussianOptions {
  TimeNs sigma_ns = 500'000'000;
  TimeNs step_ns = 5'000'000;  // sampling of the real path inside the window
  double window_sigmas = 3.0;  // the window spans +-window_sigmas * sigma
  double max_deviation_rad = 0.0;
  // < 0: the whole window (offline). >= 0: the window ends this far after the frame time, which
  // makes the smoother online with that look-ahead (the latency dvs_run's predictors have).
  TimeNs max_future_ns = -1;
};

// How far before the frame time the window reads the real path: window_sigmas · sigma plus one
// sampling step.
inline TimeNs gaussian_history_ns(const GaussianOptions& o) {
  return static_cast<TimeNs>(o.window_sigmas * static_cast<double>(o.sigma_ns)) + o.step_ns;
}

// Gaussian smoothing: the weighted mean, in the tangent space at the frame's own real pose, of
// the real path over a +-3 sigma window around the frame time. With the whole window it is the
// offline (non-causal) upper reference for what smoothing alone can reach. With a look-ahead
// shorter than 3 sigma the window is one-sided, and its mean would lag a pan by the window's mean
// time; so the estimate is the Gaussian-weighted local linear fit's value at the frame time,
// which is the plain mean for a symmetric window and follows a constant-rate pan without lag.
// `data`: where the real path has data (PoseSource::span()); at either end of it the window
// keeps only the samples inside, so the look-ahead or the history shrinks smoothly to what the
// log has (the rule and why: baselines.cpp). Unbounded (the default): the whole window is read.
Quat gaussian_smoothed(const OrientationFn& real, TimeNs frame_time_ns,
                       const GaussianOptions& options, const DataSpan& data = {});

// Whole-clip helpers: one virtual pose per frame time (frame times strictly increasing).
PosePath causal_exponential_path(const OrientationFn& real, const std::vector<TimeNs>& frame_times,
                                 const ExponentialOptions& options = {});
PosePath offline_gaussian_path(const OrientationFn& real, const std::vector<TimeNs>& frame_times,
                               const GaussianOptions& options = {});

// Moves `virt` toward `real` so that the angle between them is at most max_rad (0 = no limit).
Quat limit_deviation(const Quat& virt, const Quat& real, double max_rad);

}  // namespace dvs::core::smoothing
