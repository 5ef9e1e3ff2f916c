#include "dvs/engine/ops/elementwise.hpp"
#include "dvs/engine/simd/dispatch.hpp"
#include "kernels.hpp"

namespace dvs::engine::ops {

void relu_forward(const float* x, float* y, std::size_t n, simd::Level level) {
  simd::with_level(level, [&](auto l) { kernels::Elementwise<l.value>::relu_forward(x, y, n); });
}

void relu_backward(const float* y, const float* dy, float* dx, std::size_t n, simd::Level level) {
  simd::with_level(level,
                   [&](auto l) { kernels::Elementwise<l.value>::relu_backward(y, dy, dx, n); });
}

void concat_forward(const float* a, std::size_t na, const float* b, std::size_t nb, float* y,
                    std::size_t rows, simd::Level level) {
  simd::with_level(level, [&](auto l) {
    for (std::size_t r = 0; r < rows; ++r) {
      kernels::Elementwise<l.value>::copy(a + r * na, y + r * (na + nb), na);
      kernels::Elementwise<l.value>::copy(b + r * nb, y + r * (na + nb) + na, nb);
    }
  });
}

void concat_backward(const float* dy, std::size_t na, std::size_t nb, float* da, float* db,
                     std::size_t rows, simd::Level level) {
  simd::with_level(level, [&](auto l) {
    for (std::size_t r = 0; r < rows; ++r) {
      if (da) {
        kernels::Elementwise<l.value>::add(dy + r * (na + nb), da + r * na, na);
      }
      if (db) {
        kernels::Elementwise<l.value>::add(dy + r * (na + nb) + na, db + r * nb, nb);
      }
    }
  });
}

void quat_normalize_forward(const float* q, float* y, std::size_t rows, simd::Level level) {
  simd::with_level(
      level, [&](auto l) { kernels::Elementwise<l.value>::quat_normalize_forward(q, y, rows); });
}

void quat_normalize_backward(const float* q, const float* dy, float* dq, std::size_t rows,
                             simd::Level level) {
  simd::with_level(level, [&](auto l) {
    kernels::Elementwise<l.value>::quat_normalize_backward(q, dy, dq, rows);
  });
}

}  // namespace dvs::engine::ops
