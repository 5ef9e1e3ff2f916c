#pragma once

#include <Eigen/Core>

#include "dvs/core/quaternion.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

// How far the virtual camera may turn from the real one before the output's crop window leaves
// the frame. For a pinhole it is exact and depends on the axis: a roll about the optical axis has
// far more room than a pitch (about 5 against 2.1 degrees for 16:9 at W/f 1.27 and zoom 1.15),
// so one angle for every axis either wastes the roll or lets the pitch leave the frame. Through a
// distorting lens it is one angle (a cone), taken through the lens.
namespace dvs::core::smoothing {

class CropLimit {
 public:
  CropLimit() = default;  // no limit
  // Any turn up to max_rad, whatever the axis (<= 0: no limit).
  static CropLimit cone(double max_rad);
  // The window of a pinhole virtual camera zoom·f centred on the principal point stays inside the
  // real camera's frame (at the frame centre's pose; the rolling shutter's spread is not counted).
  // zoom <= 1: no limit.
  static CropLimit pinhole_window(const Intrinsics& camera, double zoom);

  bool active() const { return kind_ != Kind::kNone; }
  // Whether `virt` keeps the window inside the frame of `real`, using only `fraction` (in (0, 1])
  // of the room in the direction of its turn: the turn scaled by 1 / fraction must still fit.
  bool fits(const Quat& virt, const Quat& real, double fraction = 1.0) const;
  // `virt` if it fits, else turned back toward `real` along its own turn until it just fits
  // (the cone: scaled to max_rad, as limit_deviation).
  Quat limit(const Quat& virt, const Quat& real) const;
  // The least room over all axes (the cone's angle; for a pinhole, pitch or yaw with a little
  // roll).
  double least_angle() const { return least_rad_; }

 private:
  bool fits_turn(const Eigen::Vector3d& turn) const;  // the turn real -> virt, as a rotation vector

  enum class Kind { kNone, kCone, kPinhole } kind_ = Kind::kNone;
  double least_rad_ = 0.0;
  Intrinsics camera_{};
  double zoom_ = 1.0;
};

// The least room of a pinhole window over all axes (CropLimit::pinhole_window(k, zoom)
// .least_angle()): the largest turn about any axis that keeps the window inside.
double pinhole_crop_margin(const Intrinsics& camera, double zoom);

}  // namespace dvs::core::smoothing
