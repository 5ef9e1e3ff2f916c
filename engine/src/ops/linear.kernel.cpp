// Compiled once per instruction set by dvs_add_simd_kernels (see arch.hpp for the rules).
#include "dvs/engine/simd/arch.hpp"
#include "kernels.hpp"

namespace dvs::engine::kernels {
namespace {
using namespace dvs::simd::this_arch;
constexpr int V = static_cast<int>(kFloatLanes);

// dst[0..n) += a * src[0..n)
void axpy(float a, const float* src, float* dst, int n) {
  const FloatBatch av(a);
  int i = 0;
  for (; i + V <= n; i += V) {
    xsimd::fma(av, FloatBatch::load_unaligned(src + i), FloatBatch::load_unaligned(dst + i))
        .store_unaligned(dst + i);
  }
  for (; i < n; ++i) {
    dst[i] += a * src[i];
  }
}
}  // namespace

template <>
void Linear<kLevel>::forward(int n, int in, int out, const float* x, const float* weight,
                             const float* bias, float* y, bool relu) {
  for (int b = 0; b < n; ++b) {
    const float* xb = x + std::size_t(b) * in;
    float* yb = y + std::size_t(b) * out;
    int o = 0;
    // Four rows at once share each load of x.
    for (; o + 4 <= out; o += 4) {
      const float* w0 = weight + std::size_t(o) * in;
      const float* w1 = w0 + in;
      const float* w2 = w1 + in;
      const float* w3 = w2 + in;
      FloatBatch a0(0.0f), a1(0.0f), a2(0.0f), a3(0.0f);
      int i = 0;
      for (; i + V <= in; i += V) {
        const FloatBatch xv = FloatBatch::load_unaligned(xb + i);
        a0 = xsimd::fma(FloatBatch::load_unaligned(w0 + i), xv, a0);
        a1 = xsimd::fma(FloatBatch::load_unaligned(w1 + i), xv, a1);
        a2 = xsimd::fma(FloatBatch::load_unaligned(w2 + i), xv, a2);
        a3 = xsimd::fma(FloatBatch::load_unaligned(w3 + i), xv, a3);
      }
      float s[4] = {xsimd::hadd(a0), xsimd::hadd(a1), xsimd::hadd(a2), xsimd::hadd(a3)};
      for (; i < in; ++i) {
        s[0] += w0[i] * xb[i];
        s[1] += w1[i] * xb[i];
        s[2] += w2[i] * xb[i];
        s[3] += w3[i] * xb[i];
      }
      for (int r = 0; r < 4; ++r) {
        const float v = s[r] + (bias ? bias[o + r] : 0.0f);
        yb[o + r] = (relu && !(v > 0.0f)) ? 0.0f : v;
      }
    }
    for (; o < out; ++o) {
      const float* w0 = weight + std::size_t(o) * in;
      FloatBatch a0(0.0f);
      int i = 0;
      for (; i + V <= in; i += V) {
        a0 = xsimd::fma(FloatBatch::load_unaligned(w0 + i), FloatBatch::load_unaligned(xb + i), a0);
      }
      float s = xsimd::hadd(a0);
      for (; i < in; ++i) {
        s += w0[i] * xb[i];
      }
      const float v = s + (bias ? bias[o] : 0.0f);
      yb[o] = (relu && !(v > 0.0f)) ? 0.0f : v;
    }
  }
}

template <>
void Linear<kLevel>::backward(int n, int in, int out, const float* x, const float* weight,
                              const float* dy, float* dx, float* dweight, float* dbias) {
  for (int b = 0; b < n; ++b) {
    const float* xb = x + std::size_t(b) * in;
    const float* gb = dy + std::size_t(b) * out;
    for (int o = 0; o < out; ++o) {
      const float g = gb[o];
      if (dbias) {
        dbias[o] += g;
      }
      if (dweight) {
        axpy(g, xb, dweight + std::size_t(o) * in, in);
      }
      if (dx) {
        axpy(g, weight + std::size_t(o) * in, dx + std::size_t(b) * in, in);
      }
    }
  }
}

}  // namespace dvs::engine::kernels
