#include "dvs/engine/ops/linear.hpp"

namespace dvs::engine::ops {

void linear_forward_reference(const LinearShape& s, const float* x, const float* weight,
                              const float* bias, float* y) {
  for (int n = 0; n < s.n; ++n) {
    for (int o = 0; o < s.out; ++o) {
      float sum = bias ? bias[o] : 0.0f;
      for (int i = 0; i < s.in; ++i) {
        sum += weight[std::size_t(o) * s.in + i] * x[std::size_t(n) * s.in + i];
      }
      y[std::size_t(n) * s.out + o] = sum;
    }
  }
}

void linear_backward_reference(const LinearShape& s, const float* x, const float* weight,
                               const float* dy, float* dx, float* dweight, float* dbias) {
  for (int n = 0; n < s.n; ++n) {
    for (int o = 0; o < s.out; ++o) {
      const float g = dy[std::size_t(n) * s.out + o];
      if (dbias) {
        dbias[o] += g;
      }
      for (int i = 0; i < s.in; ++i) {
        if (dweight) {
          dweight[std::size_t(o) * s.in + i] += g * x[std::size_t(n) * s.in + i];
        }
        if (dx) {
          dx[std::size_t(n) * s.in + i] += g * weight[std::size_t(o) * s.in + i];
        }
      }
    }
  }
}

}  // namespace dvs::engine::ops
