#pragma once

#include <span>

#include "dvs/core/horizon/gravity_estimator.hpp"
#include "dvs/core/motion/pose_lookup.hpp"
#include "dvs/core/smoothing/crop_limit.hpp"

namespace dvs::core::horizon {

struct HorizonLockOptions {
  double roll_rad = 0.0;  // the output's roll to hold (camera_roll's sign); 0 = level
  // How fast the lock's strength may change (1/s): when the crop margin will not allow the roll
  // correction, the lock yields at this rate, starting early enough (within the look-ahead) to
  // be out of the way in time, and comes back at the same rate once the margin allows.
  double strength_rate_per_s = 2.5;
  // The lock may use this fraction of the crop margin; the rest stays for the smoothing, so a
  // yielding lock does not pin the virtual camera to the crop's edge (where it would shake with
  // the real one).
  double margin_fraction = 0.85;
  // Below this tilt (sine of the optical axis' angle from the vertical) the roll is meaningless;
  // the lock fades out linearly between it and twice it.
  double min_tilt_sin = 0.15;
  GravityFilterOptions gravity;
  void validate() const;  // throws std::invalid_argument
};

// What the lock did for one frame.
struct HorizonLockResult {
  Quat virtual_pose;           // after the lock
  double strength = 0.0;       // 0..1: the fraction of the roll correction applied
  double needed_rad = 0.0;     // the roll correction that full strength applies
  double roll_rad = 0.0;       // the output's roll after the lock (against the estimate)
  bool gravity_known = false;  // false before the first accelerometer sample: nothing done
};

// Horizon lock as a post-step on the virtual orientation V (any predictor's): V is turned about
// its optical axis by strength · (target − roll(V)). The strength is the largest value in [0, 1]
// that keeps V's turn from the real orientation inside margin_fraction of the crop's room in its
// direction (the crop limit: the same test the stabilizer applies afterwards), at the frame centre
// and at the future real poses of the look-ahead; a future pose that needs a weaker lock lowers
// the strength now by `strength_rate_per_s` per second of distance, so the lock yields smoothly
// before the margin runs out. When even that is too late (the look-ahead did not see it coming),
// the crop wins at once. Stateful: call once per frame, in order.
class HorizonLock {
 public:
  explicit HorizonLock(const HorizonLockOptions& options = {});

  // `real_now` = q_r at the frame centre `t`; `real_future` = q_r at the look-ahead times
  // `future_dt_s` seconds after it (same length). An inactive crop limit: none.
  HorizonLockResult apply(const Quat& virtual_pose, TimeNs t, const Quat& real_now,
                          std::span<const Quat> real_future, std::span<const double> future_dt_s,
                          const smoothing::CropLimit& crop, const GravityEstimator& gravity);
  const HorizonLockOptions& options() const { return options_; }

 private:
  HorizonLockOptions options_;
  std::optional<double> strength_;
  std::optional<TimeNs> last_t_;
};

}  // namespace dvs::core::horizon
