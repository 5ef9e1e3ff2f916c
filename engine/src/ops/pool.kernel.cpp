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
          // Row-major first maximum: an equal column maximum wins only from an earlier row.
          for (int kx = 1; kx < k; ++kx) {
            const float v = vmax[b + kx];
            const int r = static_cast<int>(vidx[b + kx]);
            if (v > best || (v == best && r < best_i / k)) {
              best = v;
              best_i = r * k + kx;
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

// The windows are disjoint and each sends its gradient to one pixel: a scatter, one addition per
// window at its winner, with the winner's row offset and column taken from tables (no division
// per window). It touches only the winners' cache lines, where a masked add over the window
// rows (the earlier form of this kernel) reads and writes all of dx: at the first stage's shape
// that was 0.4x to 1x the reference scatter's speed (bench_engine_pool). One addition per
// window, as in the reference, so the result is bit-identical (a -0 in dx stays -0).
template <>
void Pool<kLevel>::backward(int planes, int h, int w, int k, const float* dy,
                            const std::uint8_t* argmax, float* dx) {
  const int oh = h / k, ow = w / k;
  std::size_t row_off[256];
  int col_of[256];
  bool valid[256];
  for (int i = 0; i < 256; ++i) {
    valid[i] = i < k * k;  // other values are not window positions (the reference's is UB)
    row_off[i] = valid[i] ? std::size_t(i / k) * std::size_t(w) : 0;
    col_of[i] = valid[i] ? i % k : 0;
  }
  for (int p = 0; p < planes; ++p) {
    for (int py = 0; py < oh; ++py) {
      const std::size_t out_row = (std::size_t(p) * oh + py) * ow;
      float* rows = dx + (std::size_t(p) * h + std::size_t(py) * k) * w;
      for (int ox = 0; ox < ow; ++ox) {
        const int a = argmax[out_row + ox];
        if (valid[a]) {
          rows[row_off[a] + std::size_t(ox * k + col_of[a])] += dy[out_row + ox];
        }
      }
    }
  }
}

}  // namespace dvs::engine::kernels
