#include "dvs/core/lens/lens_plausibility.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dvs::core {
namespace {

std::string num(double v) {
  return plausibility_number(v);
}

}  // namespace

void check_lens_over_frame(const LensModel& lens, const std::string& what) {
  const Intrinsics& k = lens.intrinsics();
  if (!(k.cx >= 0.0 && k.cx <= k.width && k.cy >= 0.0 && k.cy <= k.height)) {
    throw ImplausibleValue(what + ": principal point (" + num(k.cx) + ", " + num(k.cy) +
                           ") px; expected inside the " + std::to_string(k.width) + "x" +
                           std::to_string(k.height) +
                           " frame (the optical axis meets the sensor; it is near the centre)");
  }
  if (lens.is_pinhole()) {
    check_focal_length(k.fx, k.width, what);
    return;
  }
  // The farthest corner, as a distorted normalized radius, against the largest one the radial map
  // reaches while it still grows (at valid_radius()).
  double corner = 0.0;
  for (const double u : {0.0, static_cast<double>(k.width)}) {
    for (const double v : {0.0, static_cast<double>(k.height)}) {
      corner = std::max(corner, std::hypot((u - k.cx) / k.fx, (v - k.cy) / k.fy));
    }
  }
  const double fold = lens.valid_radius();
  double reach = 0.0;
  std::string at;
  if (lens.kind() == LensKind::kFisheye) {
    reach = lens.fisheye_theta_d(fold);
    at = "theta " + num(fold * 180.0 / std::numbers::pi) + " deg";
  } else {
    reach = lens.distort({fold, 0.0}).x();
    at = "undistorted radius " + num(fold);
  }
  if (!(corner <= reach)) {
    throw ImplausibleValue(
        what + ": the distortion stops growing at " + at + " (distorted radius " + num(reach) +
        "), but the frame's farthest corner lies at distorted radius " + num(corner) + " (fx " +
        num(k.fx) +
        " px); expected the lens's radial map to increase over the whole "
        "frame (past the fold two rays land on one pixel: a profile of another lens, or a focal "
        "length that is not this lens's)");
  }
  // The field the frame's width spans: a distortion can grow monotonically and still squeeze
  // the frame into a sliver of a degree (k1 = 1e10).
  double fov = 0.0;
  for (const double u : {0.0, static_cast<double>(k.width)}) {
    const Unprojection ray = lens.unproject({u, k.cy});
    if (!ray.converged) {
      throw ImplausibleValue(what + ": the lens cannot be inverted at the frame's edge (x " +
                             num(u) + " px); expected a lens whose field covers the frame");
    }
    fov += std::acos(std::clamp(ray.ray.normalized().z(), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  }
  if (!(fov >= kMinFieldOfViewDeg)) {
    throw ImplausibleValue(what + ": the frame's width spans a " + num(fov) +
                           " deg field through this lens; expected at least " +
                           num(kMinFieldOfViewDeg) +
                           " deg (no camera sees less: the distortion coefficients or the focal "
                           "length are not a lens's)");
  }
}

}  // namespace dvs::core
