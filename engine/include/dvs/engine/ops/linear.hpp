#pragma once

#include <cstddef>

#include "dvs/engine/simd/level.hpp"

namespace dvs::engine::ops {

// Fully connected layer over a batch: y[n][o] = b[o] + sum_i W[o][i] x[n][i] (PyTorch layout,
// W is [out][in] row-major). bias may be null.
struct LinearShape {
  int n = 1, in = 1, out = 1;
  double flops() const { return 2.0 * n * in * out; }
};

void linear_forward_reference(const LinearShape& s, const float* x, const float* weight,
                              const float* bias, float* y);
// Accumulates (+=) into dx, dweight, dbias (each nullable).
void linear_backward_reference(const LinearShape& s, const float* x, const float* weight,
                               const float* dy, float* dx, float* dweight, float* dbias);

void linear_forward(const LinearShape& s, const float* x, const float* weight, const float* bias,
                    float* y, bool relu = false, simd::Level level = simd::best_level());
void linear_backward(const LinearShape& s, const float* x, const float* weight, const float* dy,
                     float* dx, float* dweight, float* dbias,
                     simd::Level level = simd::best_level());

}  // namespace dvs::engine::ops
