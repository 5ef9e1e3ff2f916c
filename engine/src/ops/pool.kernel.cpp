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

// The windows are disjoint, so the scatter is a masked add over the input rows: per row chunk,
// each column learns which window row (if any) receives its window's gradient, then every input
// row adds the gradient where it is that row. One addition per argmax element and none elsewhere
// (a select, not a +0, so a -0 in dx stays -0), hence bit-identical to the reference scatter.
template <>
void Pool<kLevel>::backward(int planes, int h, int w, int k, const float* dy,
                            const std::uint8_t* argmax, float* dx) {
  const int oh = h / k, ow = w / k;
  // Each argmax column: its window's dy; the other columns hold stale finite values, masked off.
  alignas(64) float grad[kChunk] = {};
  alignas(64) float grad_row[kChunk];  // each column: the window row of its argmax, or -1
  // Window index -> row and column, so the per-output work is two table reads, no division.
  std::uint8_t row_of[256], col_of[256];
  for (int i = 0; i < k * k; ++i) {
    row_of[i] = static_cast<std::uint8_t>(i / k);
    col_of[i] = static_cast<std::uint8_t>(i % k);
  }
  for (int i = k * k; i < 256; ++i) {
    row_of[i] = 255;  // not a window position: no row receives it (the reference's is UB)
    col_of[i] = 0;
  }
  const int chunk = (kChunk / k) * k;
  const FloatBatch none(-1.0f);
  for (int p = 0; p < planes; ++p) {
    for (int py = 0; py < oh; ++py) {
      const std::size_t out_row = (std::size_t(p) * oh + py) * ow;
      float* rows = dx + (std::size_t(p) * h + std::size_t(py) * k) * w;
      for (int c0 = 0; c0 < ow * k; c0 += chunk) {
        const int cols = (ow * k - c0) < chunk ? (ow * k - c0) : chunk;
        for (int x0 = 0; x0 < cols; x0 += V) {  // kChunk is a multiple of V: stays inside
          none.store_aligned(grad_row + x0);
        }
        for (int ox = 0; ox < cols / k; ++ox) {
          const std::size_t o = out_row + c0 / k + ox;
          const int col = ox * k + col_of[argmax[o]];
          grad[col] = dy[o];
          grad_row[col] = static_cast<float>(row_of[argmax[o]]);
        }
        for (int r = 0; r < k; ++r) {
          float* d = rows + std::size_t(r) * w + c0;
          const FloatBatch row(static_cast<float>(r));
          int x0 = 0;
          for (; x0 + V <= cols; x0 += V) {
            const auto hit = FloatBatch::load_aligned(grad_row + x0) == row;
            const FloatBatch cur = FloatBatch::load_unaligned(d + x0);
            xsimd::select(hit, cur + FloatBatch::load_aligned(grad + x0), cur)
                .store_unaligned(d + x0);
          }
          for (; x0 < cols; ++x0) {
            if (grad_row[x0] == static_cast<float>(r)) {
              d[x0] += grad[x0];
            }
          }
        }
      }
    }
  }
}

}  // namespace dvs::engine::kernels
