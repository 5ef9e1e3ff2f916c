#pragma once

#include <cstdint>

#include "dvs/engine/simd/level.hpp"

namespace dvs::engine::ops {

// k x k max-pool, stride k, floor mode (trailing rows/columns that do not fill a window are
// dropped), NCHW over `planes` = n*c planes of h x w. y is [planes][h/k][w/k]. argmax holds, per
// output, ky*k+kx of the first maximum of its window in row-major order.
struct MaxPoolShape {
  int planes = 1, h = 1, w = 1, k = 4;
  int out_h() const { return h / k; }
  int out_w() const { return w / k; }
};

void maxpool_forward_reference(const MaxPoolShape& s, const float* x, float* y,
                               std::uint8_t* argmax);
// dx += scatter of dy to each window's argmax.
void maxpool_backward_reference(const MaxPoolShape& s, const float* dy, const std::uint8_t* argmax,
                                float* dx);

void maxpool_forward(const MaxPoolShape& s, const float* x, float* y, std::uint8_t* argmax,
                     simd::Level level = simd::best_level());
void maxpool_backward(const MaxPoolShape& s, const float* dy, const std::uint8_t* argmax, float* dx,
                      simd::Level level = simd::best_level());

}  // namespace dvs::engine::ops
