// Compiled once per instruction set by dvs_add_simd_kernels (see arch.hpp for the rules).
#include "dvs/engine/simd/arch.hpp"
#include "kernels.hpp"

namespace dvs::engine::kernels {
namespace {
using namespace dvs::simd::this_arch;
constexpr int V = static_cast<int>(kFloatLanes);
constexpr int kChunk = 256;  // columns per pass; multiple of every lane count
}  // namespace

template <>
void Pool<kLevel>::forward(int planes, int h, int w, int k, const float* x, float* y,
                           std::uint8_t* argmax) {
  const int oh = h / k, ow = w / k;
  alignas(64) float vmax[kChunk];
  alignas(64) float vidx[kChunk];
  // Column chunks hold whole windows: a multiple of k columns not above kChunk.
  const int chunk = (kChunk / k) * k;
  for (int p = 0; p < planes; ++p) {
    const float* xp = x + std::size_t(p) * h * w;
    for (int py = 0; py < oh; ++py) {
      const float* rows = xp + std::size_t(py) * k * w;
      for (int c0 = 0; c0 < ow * k; c0 += chunk) {
        const int cols = (ow * k - c0) < chunk ? (ow * k - c0) : chunk;
        int x0 = 0;
        for (; x0 + V <= cols; x0 += V) {
          FloatBatch best = FloatBatch::load_unaligned(rows + c0 + x0);
          FloatBatch best_r(0.0f);
          for (int r = 1; r < k; ++r) {
            const FloatBatch v = FloatBatch::load_unaligned(rows + std::size_t(r) * w + c0 + x0);
            const auto greater = v > best;
            best = xsimd::select(greater, v, best);
            best_r = xsimd::select(greater, FloatBatch(static_cast<float>(r)), best_r);
          }
          best.store_aligned(vmax + x0);
          best_r.store_aligned(vidx + x0);
        }
        for (; x0 < cols; ++x0) {
          float best = rows[c0 + x0];
          float best_r = 0.0f;
          for (int r = 1; r < k; ++r) {
            const float v = rows[std::size_t(r) * w + c0 + x0];
            if (v > best) {
              best = v;
              best_r = static_cast<float>(r);
            }
          }
          vmax[x0] = best;
          vidx[x0] = best_r;
        }
        const std::size_t out_off = (std::size_t(p) * oh + py) * ow + c0 / k;
        for (int ox = 0; ox < cols / k; ++ox) {
          const int b = ox * k;
          float best = vmax[b];
          int best_i = static_cast<int>(vidx[b]) * k;
          for (int kx = 1; kx < k; ++kx) {
            if (vmax[b + kx] > best) {
              best = vmax[b + kx];
              best_i = static_cast<int>(vidx[b + kx]) * k + kx;
            }
          }
          y[out_off + ox] = best;
          if (argmax) {
            argmax[out_off + ox] = static_cast<std::uint8_t>(best_i);
          }
        }
      }
    }
  }
}

}  // namespace dvs::engine::kernels
