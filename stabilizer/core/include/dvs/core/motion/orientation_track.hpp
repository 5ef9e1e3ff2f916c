#pragma once

#include <span>
#include <vector>

#include "dvs/core/motion/pose_lookup.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

// Orientation at any int64-ns time from time-sorted samples (strictly increasing t_ns):
// interpolated along the shortest arc between the two samples around t; clamped (and flagged)
// outside [first, last]; kEmpty for no samples. O(log n), allocation-free.
PoseLookup orientation_at(std::span<const TimedQuat> samples, TimeNs t,
                          InterpolationMethod method = InterpolationMethod::kSlerp);

// The whole log's orientation, for offline work and time sync.
class OrientationTrack final : public PoseSource {
 public:
  OrientationTrack() = default;
  // Takes samples sorted by strictly increasing t_ns (throws std::invalid_argument otherwise).
  explicit OrientationTrack(std::vector<TimedQuat> samples,
                            InterpolationMethod method = InterpolationMethod::kSlerp);
  // Integrates a gyro log (see gyro_integration.hpp for the convention).
  static OrientationTrack from_gyro(std::span<const GyroSample> gyro,
                                    InterpolationMethod method = InterpolationMethod::kSlerp);

  PoseLookup at(TimeNs t) const override { return orientation_at(samples_, t, method_); }
  // Rotation from the camera at t_from to the camera at t_to: q(t_to) ⊗ q(t_from)*, so that
  // X_to = R(result)·X_from for camera-frame coordinates. Status is the worse of the two.
  PoseLookup relative(TimeNs t_from, TimeNs t_to) const;

  std::span<const TimedQuat> samples() const { return samples_; }
  bool empty() const { return samples_.empty(); }
  TimeNs front_time() const { return samples_.front().t_ns; }
  TimeNs back_time() const { return samples_.back().t_ns; }

 private:
  std::vector<TimedQuat> samples_;
  InterpolationMethod method_ = InterpolationMethod::kSlerp;
};

// OIS lens offset at time t, linearly interpolated; clamped and flagged outside the samples;
// (0, 0) with kEmpty when there are none (a camera without OIS).
struct OisLookup {
  double ox = 0.0;
  double oy = 0.0;
  LookupStatus status = LookupStatus::kEmpty;
};
OisLookup ois_at(std::span<const OisSample> samples, TimeNs t);

}  // namespace dvs::core
