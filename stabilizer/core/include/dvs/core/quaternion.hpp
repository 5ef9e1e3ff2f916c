#pragma once

#include <Eigen/Core>

namespace dvs::core {

// A rotation as a unit quaternion stored (x, y, z, w), composed with the Hamilton product.
// R(q) maps world coordinates to camera coordinates and R(p * q) = R(p) R(q).
struct Quat {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double w = 1.0;

  static Quat identity() { return {}; }
  // Rotation by `angle` radians about `axis` (need not be unit length; zero gives identity).
  static Quat from_axis_angle(const Eigen::Vector3d& axis, double angle);
};

Quat operator*(const Quat& p, const Quat& q);
Quat conjugate(const Quat& q);
double norm(const Quat& q);
// Unit quaternion in the direction of q; identity when |q| is below 1e-12.
Quat normalized(const Quat& q);
// The same rotation with w >= 0, so two quaternions compare component-wise.
Quat canonical(const Quat& q);
Eigen::Matrix3d to_rotation_matrix(const Quat& q);
// Rotation angle in radians between two rotations, in [0, pi].
double angle_between(const Quat& a, const Quat& b);

}  // namespace dvs::core
