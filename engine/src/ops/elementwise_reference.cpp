#include <cmath>
#include <cstring>

#include "dvs/engine/ops/elementwise.hpp"

namespace dvs::engine::ops {

void relu_forward_reference(const float* x, float* y, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    y[i] = x[i] > 0.0f ? x[i] : 0.0f;
  }
}

void relu_backward_reference(const float* y, const float* dy, float* dx, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (y[i] > 0.0f) {
      dx[i] += dy[i];
    }
  }
}

void concat_forward_reference(const float* a, std::size_t na, const float* b, std::size_t nb,
                              float* y, std::size_t rows) {
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t i = 0; i < na; ++i) {
      y[r * (na + nb) + i] = a[r * na + i];
    }
    for (std::size_t i = 0; i < nb; ++i) {
      y[r * (na + nb) + na + i] = b[r * nb + i];
    }
  }
}

void concat_backward_reference(const float* dy, std::size_t na, std::size_t nb, float* da,
                               float* db, std::size_t rows) {
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t i = 0; da && i < na; ++i) {
      da[r * na + i] += dy[r * (na + nb) + i];
    }
    for (std::size_t i = 0; db && i < nb; ++i) {
      db[r * nb + i] += dy[r * (na + nb) + na + i];
    }
  }
}

void quat_normalize_forward_reference(const float* q, float* y, std::size_t rows) {
  for (std::size_t r = 0; r < rows; ++r) {
    const float* a = q + 4 * r;
    const double norm = std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2] +
                                  double(a[3]) * a[3]);
    const double inv = norm < kQuatNormEpsilon ? 1.0 : 1.0 / norm;
    for (int i = 0; i < 4; ++i) {
      y[4 * r + i] = static_cast<float>(a[i] * inv);
    }
  }
}

void quat_normalize_backward_reference(const float* q, const float* dy, float* dq,
                                       std::size_t rows) {
  for (std::size_t r = 0; r < rows; ++r) {
    const float* a = q + 4 * r;
    const float* g = dy + 4 * r;
    const double norm = std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2] +
                                  double(a[3]) * a[3]);
    if (norm < kQuatNormEpsilon) {
      for (int i = 0; i < 4; ++i) {
        dq[4 * r + i] += g[i];
      }
      continue;
    }
    double yg = 0.0;
    double y[4];
    for (int i = 0; i < 4; ++i) {
      y[i] = a[i] / norm;
      yg += y[i] * g[i];
    }
    for (int i = 0; i < 4; ++i) {
      dq[4 * r + i] += static_cast<float>((g[i] - y[i] * yg) / norm);
    }
  }
}

}  // namespace dvs::engine::ops
