// Compiled once per instruction set by dvs_add_simd_kernels (see arch.hpp for the rules).
#include "dvs/engine/ops/elementwise.hpp"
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

namespace {
// Quaternion rows are transposed through the stack so that each lane holds one row: V rows per
// step, the last block zero-padded (a zero row is below the threshold and is never stored).
struct QuatBlock {
  alignas(64) float c[4][kFloatLanes];
};

void load_quats(const float* src, std::size_t count, QuatBlock& b) {
  for (std::size_t l = 0; l < V; ++l) {
    for (int i = 0; i < 4; ++i) {
      b.c[i][l] = l < count ? src[4 * l + i] : 0.0f;
    }
  }
}

void store_quats(const QuatBlock& b, std::size_t count, float* dst) {
  for (std::size_t l = 0; l < count; ++l) {
    for (int i = 0; i < 4; ++i) {
      dst[4 * l + i] = b.c[i][l];
    }
  }
}

FloatBatch quat_norm(const FloatBatch (&c)[4]) {
  FloatBatch n2 = c[0] * c[0];
  for (int i = 1; i < 4; ++i) {
    n2 = xsimd::fma(c[i], c[i], n2);
  }
  return xsimd::sqrt(n2);
}
}  // namespace

template <>
void Elementwise<kLevel>::quat_normalize_forward(const float* q, float* y, std::size_t rows) {
  const FloatBatch eps(ops::kQuatNormEpsilon);
  QuatBlock b;
  for (std::size_t r = 0; r < rows; r += V) {
    const std::size_t count = rows - r < V ? rows - r : V;
    load_quats(q + 4 * r, count, b);
    FloatBatch c[4];
    for (int i = 0; i < 4; ++i) {
      c[i] = FloatBatch::load_aligned(b.c[i]);
    }
    const FloatBatch norm = quat_norm(c);
    // Below the threshold divide by one: the identity, exactly.
    const FloatBatch div = xsimd::select(norm < eps, FloatBatch(1.0f), norm);
    for (int i = 0; i < 4; ++i) {
      (c[i] / div).store_aligned(b.c[i]);
    }
    store_quats(b, count, y + 4 * r);
  }
}

template <>
void Elementwise<kLevel>::quat_normalize_backward(const float* q, const float* dy, float* dq,
                                                  std::size_t rows) {
  const FloatBatch eps(ops::kQuatNormEpsilon);
  QuatBlock bq, bg, bd;
  for (std::size_t r = 0; r < rows; r += V) {
    const std::size_t count = rows - r < V ? rows - r : V;
    load_quats(q + 4 * r, count, bq);
    load_quats(dy + 4 * r, count, bg);
    load_quats(dq + 4 * r, count, bd);
    FloatBatch c[4], g[4];
    for (int i = 0; i < 4; ++i) {
      c[i] = FloatBatch::load_aligned(bq.c[i]);
      g[i] = FloatBatch::load_aligned(bg.c[i]);
    }
    const FloatBatch norm = quat_norm(c);
    const auto below = norm < eps;
    const FloatBatch div = xsimd::select(below, FloatBatch(1.0f), norm);
    FloatBatch u[4];
    FloatBatch ug(0.0f);
    for (int i = 0; i < 4; ++i) {
      u[i] = c[i] / div;
      ug = xsimd::fma(u[i], g[i], ug);
    }
    // (I - u u^T) g / |q| above the threshold, g itself below it.
    const FloatBatch zero(0.0f);
    ug = xsimd::select(below, zero, ug);
    for (int i = 0; i < 4; ++i) {
      const FloatBatch grad = xsimd::fnma(u[i], ug, g[i]) / div;
      (FloatBatch::load_aligned(bd.c[i]) + grad).store_aligned(bd.c[i]);
    }
    store_quats(bd, count, dq + 4 * r);
  }
}

}  // namespace dvs::engine::kernels
