#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

// Camera lens models: a ray in the camera frame (x right, y down, z forward) <-> a pixel
// ((0, 0) = top-left corner of the frame, as everywhere in dvs). All three share the intrinsics
// fx, fy, cx, cy; they differ in how the normalized point is distorted.
//
//   pinhole     (x, y) = (X/Z, Y/Z); pixel = (fx x + cx, fy y + cy)
//   fisheye     OpenCV's cv::fisheye (Kannala-Brandt, no skew): theta = atan2(|(X, Y)|, Z),
//               theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
//               (x, y) = theta_d (X, Y) / |(X, Y)|. Rays beyond 90 degrees are fine.
//   radial-     OpenCV's standard model (cv::projectPoints with k1, k2, p1, p2, k3): with
//   tangential  (a, b) = (X/Z, Y/Z) and r^2 = a^2 + b^2,
//               x = a (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 a b + p2 (r^2 + 2 a^2),
//               y = b (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 b^2) + 2 p2 a b.
//
// A real calibration's polynomial folds back beyond the calibrated field (theta_d or the radial
// factor stops growing). Each model keeps the radius up to which its radial map is increasing
// (`valid_radius()`: theta for the fisheye, r for radial-tangential, in [0, limit]); projection
// outside it is refused (nullopt) instead of answering a pixel that another ray also maps to.
enum class LensKind : std::uint8_t { kPinhole, kFisheye, kRadialTangential };

const char* to_string(LensKind kind);  // "pinhole", "opencv_fisheye", "opencv_standard"

struct LensInverseOptions {
  // Newton stops when the re-projected point is within this many pixels of the asked one.
  double tolerance_px = 1e-9;
  int max_iterations = 30;
};

struct Unprojection {
  Eigen::Vector3d ray = Eigen::Vector3d::UnitZ();  // unit length
  int iterations = 0;                              // Newton steps taken (0 for the pinhole)
  bool converged = false;    // false: outside the lens's valid field, or no convergence in time
  double residual_px = 0.0;  // |project(ray) - pixel| at the last step
};

class LensModel {
 public:
  LensModel() = default;  // an invalid pinhole of size 0; use the factories
  static LensModel pinhole(const Intrinsics& k);
  // k = (k1, k2, k3, k4).
  static LensModel fisheye(const Intrinsics& k, const std::array<double, 4>& coeffs);
  // coeffs = (k1, k2, p1, p2, k3), OpenCV's order.
  static LensModel radial_tangential(const Intrinsics& k, const std::array<double, 5>& coeffs);

  LensKind kind() const { return kind_; }
  bool is_pinhole() const { return kind_ == LensKind::kPinhole; }
  const Intrinsics& intrinsics() const { return k_; }
  // Fisheye: k1..k4 then 0; radial-tangential: k1, k2, p1, p2, k3; pinhole: zeros.
  const std::array<double, 5>& coeffs() const { return d_; }
  double valid_radius() const { return valid_radius_; }

  // The same lens for a frame of w x h (focal lengths and principal point scale with the size;
  // the distortion, a function of the normalized point, does not change).
  LensModel scaled_to(int w, int h) const;
  // The same lens with its focal lengths multiplied by `zoom` about the same principal point
  // (the output camera of a crop that keeps the lens's look).
  LensModel zoomed(double zoom) const;
  // The same lens with the principal point moved by (dx, dy) pixels (an OIS lens shift).
  LensModel shifted(double dx, double dy) const;

  // Ray -> pixel; nullopt behind the camera (pinhole and radial-tangential: Z <= 0) or outside
  // valid_radius().
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& ray) const;
  // Pixel -> unit ray, by Newton iteration on the distortion (closed form for the pinhole).
  Unprojection unproject(const Eigen::Vector2d& pixel,
                         const LensInverseOptions& options = {}) const;

  // The distortion on normalized coordinates, for the models that have one on the plane Z = 1
  // (pinhole: identity; radial-tangential: the formula above; fisheye: (a, b) -> theta_d (a, b)/r
  // with theta = atan(r)). `jacobian`, when given, receives d(distorted)/d(undistorted).
  Eigen::Vector2d distort(const Eigen::Vector2d& undistorted,
                          Eigen::Matrix2d* jacobian = nullptr) const;
  // Fisheye only: theta -> theta_d and its derivative.
  double fisheye_theta_d(double theta, double* derivative = nullptr) const;

  std::string describe() const;  // "opencv_fisheye f 512.0x512.0 c (320.0, 240.0) k ..."

 private:
  void validate_and_find_limit();
  Eigen::Vector2d to_pixel(const Eigen::Vector2d& normalized) const {
    return {k_.fx * normalized.x() + k_.cx, k_.fy * normalized.y() + k_.cy};
  }

  LensKind kind_ = LensKind::kPinhole;
  Intrinsics k_;
  std::array<double, 5> d_{};
  double valid_radius_ = 0.0;
};

}  // namespace dvs::core
