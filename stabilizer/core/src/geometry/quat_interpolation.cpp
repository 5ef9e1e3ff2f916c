#include "dvs/core/geometry/quat_interpolation.hpp"

#include <cmath>

namespace dvs::core {
namespace {

double dot(const Quat& a, const Quat& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
}

Quat negated(const Quat& q) {
  return {-q.x, -q.y, -q.z, -q.w};
}

Quat blend(const Quat& a, double wa, const Quat& b, double wb) {
  return {wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z, wa * a.w + wb * b.w};
}

}  // namespace

Quat nlerp(const Quat& a, const Quat& b, double u) {
  const Quat bb = dot(a, b) < 0.0 ? negated(b) : b;
  return normalized(blend(a, 1.0 - u, bb, u));
}

Quat slerp(const Quat& a, const Quat& b, double u) {
  double c = dot(a, b);
  Quat bb = b;
  if (c < 0.0) {
    c = -c;
    bb = negated(b);
  }
  // Half-angle between the two (θ/2 of the relative rotation), computed stably with atan2.
  const Quat d = blend(bb, 1.0, a, -c);  // component of bb orthogonal to a
  const double s = std::sqrt(dot(d, d));
  const double half = std::atan2(s, c);
  if (half < 5e-7) {
    return normalized(blend(a, 1.0 - u, bb, u));
  }
  const double sin_half = std::sin(half);
  const double wa = std::sin((1.0 - u) * half) / sin_half;
  const double wb = std::sin(u * half) / sin_half;
  return normalized(blend(a, wa, bb, wb));
}

}  // namespace dvs::core
