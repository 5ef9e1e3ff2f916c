#include "dvs/core/losses/quat4.hpp"

namespace dvs::core::losses {

Q4 qmul(const Q4& a, const Q4& b) {
  const double ax = a[0], ay = a[1], az = a[2], aw = a[3];
  const double bx = b[0], by = b[1], bz = b[2], bw = b[3];
  return {aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
          aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz};
}

Q4 qconj(const Q4& q) {
  return {-q[0], -q[1], -q[2], q[3]};
}

double qdot(const Q4& a, const Q4& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

void qmul_backward(const Q4& a, const Q4& b, const Q4& gc, Q4* ga, Q4* gb) {
  if (ga != nullptr) {
    const Q4 d = qmul(gc, qconj(b));
    for (int i = 0; i < 4; ++i) {
      (*ga)[i] += d[i];
    }
  }
  if (gb != nullptr) {
    const Q4 d = qmul(qconj(a), gc);
    for (int i = 0; i < 4; ++i) {
      (*gb)[i] += d[i];
    }
  }
}

M3 rotation(const Q4& q) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
          2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
          2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
}

void rotation_backward(const Q4& q, const M3& g, Q4* gq) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  // d R_ij / d(x, y, z, w), accumulated entry by entry.
  (*gq)[0] += g[1] * 2 * y + g[2] * 2 * z + g[3] * 2 * y + g[4] * -4 * x + g[5] * -2 * w +
              g[6] * 2 * z + g[7] * 2 * w + g[8] * -4 * x;
  (*gq)[1] += g[0] * -4 * y + g[1] * 2 * x + g[2] * 2 * w + g[3] * 2 * x + g[5] * 2 * z +
              g[6] * -2 * w + g[7] * 2 * z + g[8] * -4 * y;
  (*gq)[2] += g[0] * -4 * z + g[1] * -2 * w + g[2] * 2 * x + g[3] * 2 * w + g[4] * -4 * z +
              g[5] * 2 * y + g[6] * 2 * x + g[7] * 2 * y;
  (*gq)[3] +=
      g[1] * -2 * z + g[2] * 2 * y + g[3] * 2 * z + g[5] * -2 * x + g[6] * -2 * y + g[7] * 2 * x;
}

M3 matmul(const M3& a, const M3& b) {
  M3 c{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double s = 0.0;
      for (int k = 0; k < 3; ++k) {
        s += a[3 * i + k] * b[3 * k + j];
      }
      c[3 * i + j] = s;
    }
  }
  return c;
}

M3 transpose(const M3& a) {
  return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]};
}

}  // namespace dvs::core::losses
