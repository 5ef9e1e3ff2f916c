#include "dvs/engine/ops/linear.hpp"
#include "dvs/engine/simd/dispatch.hpp"
#include "kernels.hpp"

namespace dvs::engine::ops {

void linear_forward(const LinearShape& s, const float* x, const float* weight, const float* bias,
                    float* y, bool relu, simd::Level level) {
  simd::with_level(level, [&](auto l) {
    kernels::Linear<l.value>::forward(s.n, s.in, s.out, x, weight, bias, y, relu);
  });
}

void linear_backward(const LinearShape& s, const float* x, const float* weight, const float* dy,
                     float* dx, float* dweight, float* dbias, simd::Level level) {
  simd::with_level(level, [&](auto l) {
    kernels::Linear<l.value>::backward(s.n, s.in, s.out, x, weight, dy, dx, dweight, dbias);
  });
}

}  // namespace dvs::engine::ops
