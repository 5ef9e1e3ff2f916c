#pragma once

#include <cstddef>
#include <cstdint>

#include "dvs/engine/simd/level.hpp"

namespace dvs::engine::ops {

// 3x3 convolution, stride 1, zero padding 1, NCHW.
//   x [n][cin][h][w], weight [cout][cin][3][3], bias [cout], y [n][cout][h][w].
struct Conv3x3Shape {
  int n = 1, cin = 1, cout = 1, h = 1, w = 1;
  std::size_t in_numel() const { return std::size_t(n) * cin * h * w; }
  std::size_t out_numel() const { return std::size_t(n) * cout * h * w; }
  std::size_t weight_numel() const { return std::size_t(cout) * cin * 9; }
  double flops() const { return 2.0 * n * cout * cin * 9.0 * h * w; }  // direct convolution
};

// ---- Plain references (the definition the optimized kernels are tested against) ----
void conv3x3_forward_reference(const Conv3x3Shape& s, const float* x, const float* weight,
                               const float* bias, float* y);
// Accumulates (+=) into dx, dweight, dbias; any of them may be null to skip it.
void conv3x3_backward_reference(const Conv3x3Shape& s, const float* x, const float* weight,
                                const float* dy, float* dx, float* dweight, float* dbias);

// ---- Optimized (xsimd, run-time dispatched) ----
// Every optimized conv needs `scratch` of conv3x3_scratch_floats(s) floats (64-byte aligned):
// a zero-bordered copy of the input (and row buffers). The caller owns it, e.g. an Arena.
std::size_t conv3x3_scratch_floats(const Conv3x3Shape& s);

// Narrow images (the 4x7 and 1x1 stages) would leave most lanes idle with pixels in the vector
// lanes; they run with output channels in the lanes instead, from weights the caller repacked
// once into [cin][9][cout'] + bias [cout'] (cout' = cout rounded up to 32, zero-padded). Pass
// that array as `channels_last`; without it every shape takes the pixels-in-lanes path.
bool conv3x3_prefers_channels_last(const Conv3x3Shape& s);
std::size_t conv3x3_channels_last_floats(const Conv3x3Shape& s);
void conv3x3_pack_channels_last(const Conv3x3Shape& s, const float* weight, const float* bias,
                                float* out);

void conv3x3_forward(const Conv3x3Shape& s, const float* x, const float* weight, const float* bias,
                     float* y, bool relu, float* scratch, simd::Level level = simd::best_level(),
                     const float* channels_last = nullptr);

// Fused conv + ReLU + k x k max-pool (stride k, floor mode): y [n][cout][h/k][w/k]. `argmax`
// (nullable) receives, per output, the index ky*k+kx of the winner inside its window (first
// maximum in row-major order), which is all the backward pass needs.
void conv3x3_relu_maxpool_forward(const Conv3x3Shape& s, int k, const float* x, const float* weight,
                                  const float* bias, float* y, std::uint8_t* argmax, float* scratch,
                                  simd::Level level = simd::best_level(),
                                  const float* channels_last = nullptr);

// Backward of the fused conv + ReLU + k x k max-pool, from its pooled output y, the gradient dy
// of y and the argmax of the forward: only a window's winner with y > 0 gets a gradient, so dx,
// dweight and dbias are sums over those pixels (at most one in k*k) instead of a convolution of
// the full-resolution, mostly-zero gradient. Accumulates (+=); dx, dweight, dbias nullable.
// The reference is the composition: ReLU mask, max-pool scatter, conv3x3_backward_reference.
void conv3x3_relu_maxpool_backward_reference(const Conv3x3Shape& s, int k, const float* x,
                                             const float* weight, const float* y, const float* dy,
                                             const std::uint8_t* argmax, float* dx, float* dweight,
                                             float* dbias);
std::size_t conv3x3_relu_maxpool_backward_scratch_floats(const Conv3x3Shape& s);
void conv3x3_relu_maxpool_backward(const Conv3x3Shape& s, int k, const float* x,
                                   const float* weight, const float* y, const float* dy,
                                   const std::uint8_t* argmax, float* dx, float* dweight,
                                   float* dbias, float* scratch,
                                   simd::Level level = simd::best_level());

// Accumulates (+=) into dx, dweight, dbias (each nullable). scratch: conv3x3_backward_scratch.
// Narrow images (conv3x3_prefers_channels_last) take a direct loop that skips zero gradients
// and the taps that fall on the border; the others a transposed convolution for dx and a
// blocked correlation for dweight.
std::size_t conv3x3_backward_scratch_floats(const Conv3x3Shape& s);
void conv3x3_backward(const Conv3x3Shape& s, const float* x, const float* weight, const float* dy,
                      float* dx, float* dweight, float* dbias, float* scratch,
                      simd::Level level = simd::best_level());

}  // namespace dvs::engine::ops
