#include "dvs/core/quaternion.hpp"

#include <algorithm>
#include <cmath>

namespace dvs::core {

Quat Quat::from_axis_angle(const Eigen::Vector3d& axis, double angle) {
  const double n = axis.norm();
  if (n == 0.0) {
    return identity();
  }
  const double s = std::sin(0.5 * angle) / n;
  return {axis.x() * s, axis.y() * s, axis.z() * s, std::cos(0.5 * angle)};
}

Quat operator*(const Quat& p, const Quat& q) {
  return {
      p.w * q.x + p.x * q.w + p.y * q.z - p.z * q.y,
      p.w * q.y - p.x * q.z + p.y * q.w + p.z * q.x,
      p.w * q.z + p.x * q.y - p.y * q.x + p.z * q.w,
      p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z,
  };
}

Quat conjugate(const Quat& q) {
  return {-q.x, -q.y, -q.z, q.w};
}

double norm(const Quat& q) {
  return std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
}

Quat normalized(const Quat& q) {
  const double n = norm(q);
  if (n < 1e-12) {
    return Quat::identity();
  }
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}

Quat canonical(const Quat& q) {
  return q.w < 0.0 ? Quat{-q.x, -q.y, -q.z, -q.w} : q;
}

Eigen::Matrix3d to_rotation_matrix(const Quat& q) {
  const double x = q.x, y = q.y, z = q.z, w = q.w;
  Eigen::Matrix3d r;
  r << 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),  //
      2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),   //
      2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y);
  return r;
}

double angle_between(const Quat& a, const Quat& b) {
  const Quat d = normalized(a * conjugate(b));
  const double v = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return 2.0 * std::atan2(v, std::abs(d.w));
}

}  // namespace dvs::core
