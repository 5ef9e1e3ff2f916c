// Compiled once per instruction set by dvs_add_simd_kernels (see arch.hpp for the rules).
#include "dvs/engine/simd/arch.hpp"
#include "kernels.hpp"

namespace dvs::engine::kernels {
namespace {
using namespace dvs::simd::this_arch;
constexpr std::size_t V = kFloatLanes;
}  // namespace

template <>
void Elementwise<kLevel>::relu_forward(const float* x, float* y, std::size_t n) {
  const FloatBatch zero(0.0f);
  std::size_t i = 0;
  for (; i + V <= n; i += V) {
    const FloatBatch v = FloatBatch::load_unaligned(x + i);
    xsimd::select(v > zero, v, zero).store_unaligned(y + i);
  }
  for (; i < n; ++i) {
    y[i] = x[i] > 0.0f ? x[i] : 0.0f;
  }
}

template <>
void Elementwise<kLevel>::relu_backward(const float* y, const float* dy, float* dx, std::size_t n) {
  const FloatBatch zero(0.0f);
  std::size_t i = 0;
  for (; i + V <= n; i += V) {
    const auto on = FloatBatch::load_unaligned(y + i) > zero;
    const FloatBatch g = xsimd::select(on, FloatBatch::load_unaligned(dy + i), zero);
    (FloatBatch::load_unaligned(dx + i) + g).store_unaligned(dx + i);
  }
  for (; i < n; ++i) {
    if (y[i] > 0.0f) {
      dx[i] += dy[i];
    }
  }
}

template <>
void Elementwise<kLevel>::copy(const float* src, float* dst, std::size_t n) {
  std::size_t i = 0;
  for (; i + V <= n; i += V) {
    FloatBatch::load_unaligned(src + i).store_unaligned(dst + i);
  }
  for (; i < n; ++i) {
    dst[i] = src[i];
  }
}

template <>
void Elementwise<kLevel>::add(const float* src, float* dst, std::size_t n) {
  std::size_t i = 0;
  for (; i + V <= n; i += V) {
    (FloatBatch::load_unaligned(dst + i) + FloatBatch::load_unaligned(src + i))
        .store_unaligned(dst + i);
  }
  for (; i < n; ++i) {
    dst[i] += src[i];
  }
}

}  // namespace dvs::engine::kernels
