// Compiled once per instruction set by dvs_add_simd_kernels. Everything here is either an
// explicit specialization for this level or has internal linkage (see arch.hpp).
#include "dvs/engine/simd/arch.hpp"
#include "kernels.hpp"

namespace dvs::engine::kernels {
namespace {

using namespace dvs::simd::this_arch;
constexpr int V = static_cast<int>(kFloatLanes);
// Output channels per register block: 8 where there are 32 vector registers, else 4.
#if defined(DVS_SIMD_ARCH_avx512) || defined(DVS_SIMD_ARCH_neon64)
constexpr int kBlock = 8;
#else
constexpr int kBlock = 4;
#endif
constexpr int kMaxStrip = 3;  // vectors of pixels per register block
static_assert(kMaxStrip * V <= kConvMaxStripFloats);

// Computes one output row for channels co0..co0+CB of one strip of S vectors starting at x0,
// into out[c * out_stride + x0 ...] (bias added, no activation). With pool_row > 0 the row is
// row pool_row of a pooling window whose running column maxima out already holds (row 0 stores
// them): out = max(out, row), so the rows of a pass never go through memory one by one. With
// `rows` (training: the argmax is kept) the row of each column maximum goes there too, the
// first row winning ties.
// A strip whose columns x0 - 1 .. x0 + S*V are inside the image reads the image itself when
// a.x is set (same values, same order: the result is the padded path's, bit for bit).
template <int CB, int S, int Cin>
inline void conv_strip(const ConvImage& a, int co0, int y, int x0, float* out,
                       std::size_t out_stride, int pool_row, float* rows) {
  const int cin = Cin > 0 ? Cin : a.cin;
  const bool direct = a.x != nullptr && x0 >= 1 && x0 + S * V < a.w;
  const float* src = direct ? a.x : a.xpad;
  const std::size_t plane = direct ? std::size_t(a.h) * a.w : std::size_t(a.rows) * a.ps;
  const std::ptrdiff_t rstride = direct ? a.w : a.ps;
  // Offset of tap row 0 (image row y - 1, column x0 - 1); with ky >= ky0 it is never negative.
  const std::ptrdiff_t row_base =
      direct ? std::ptrdiff_t(y - 1) * a.w + (x0 - 1) : std::ptrdiff_t(y - a.row0) * a.ps + x0;
  FloatBatch acc[CB][S];
  for (int c = 0; c < CB; ++c) {
    const FloatBatch b(a.bias ? a.bias[co0 + c] : 0.0f);
    for (int s = 0; s < S; ++s) {
      acc[c][s] = b;
    }
  }
  const std::size_t wstride = std::size_t(cin) * 9;
  const float* wbase = a.weight + std::size_t(co0) * wstride;
  // Taps that only ever read the zero border (the rows above the first and below the last
  // image row; the side columns of a one-pixel-wide image) add nothing: skip them.
  const int ky0 = y == 0 ? 1 : 0;
  const int ky1 = y == a.h - 1 ? 2 : 3;
  const int kx0 = Cin > 0 || a.w > 1 ? 0 : 1;
  const int kx1 = Cin > 0 || a.w > 1 ? 3 : 2;
  for (int ci = 0; ci < cin; ++ci) {
    const float* xc = src + ci * plane;
    const float* wc = wbase + ci * 9;
    for (int ky = ky0; ky < ky1; ++ky) {
      const float* r = xc + (row_base + ky * rstride);
#pragma GCC unroll 3
      for (int kx = kx0; kx < kx1; ++kx) {
        FloatBatch v[S];
        for (int s = 0; s < S; ++s) {
          v[s] = FloatBatch::load_unaligned(r + kx + s * V);
        }
        for (int c = 0; c < CB; ++c) {
          const FloatBatch wv(wc[c * wstride + ky * 3 + kx]);
          for (int s = 0; s < S; ++s) {
            acc[c][s] = xsimd::fma(v[s], wv, acc[c][s]);
          }
        }
      }
    }
  }
  if (rows != nullptr) {
    const FloatBatch row(static_cast<float>(pool_row > 0 ? pool_row : 0));
    for (int c = 0; c < CB; ++c) {
      for (int s = 0; s < S; ++s) {
        float* o = out + c * out_stride + x0 + s * V;
        float* r = rows + c * out_stride + x0 + s * V;
        if (pool_row > 0) {
          const FloatBatch best = FloatBatch::load_unaligned(o);
          const auto greater = acc[c][s] > best;
          xsimd::select(greater, acc[c][s], best).store_unaligned(o);
          xsimd::select(greater, row, FloatBatch::load_unaligned(r)).store_unaligned(r);
        } else {
          acc[c][s].store_unaligned(o);
          row.store_unaligned(r);
        }
      }
    }
    return;
  }
  for (int c = 0; c < CB; ++c) {
    for (int s = 0; s < S; ++s) {
      float* o = out + c * out_stride + x0 + s * V;
      if (pool_row > 0) {
        xsimd::max(acc[c][s], FloatBatch::load_unaligned(o)).store_unaligned(o);
      } else {
        acc[c][s].store_unaligned(o);
      }
    }
  }
}

// Columns [x_begin, width) of one output row for a channel block into out (stride between
// channels), in strips of S vectors from x_begin.
template <int CB, int S>
void conv_row(const ConvImage& a, int co0, int y, int width, float* out, std::size_t stride,
              int pool_row, float* rows, int x_begin) {
  // The flow's four channels (the first conv, most of the encoder's work): the channel count and
  // the column taps known at compile time, so the tap loop unrolls (2 % faster measured).
  if (a.cin == 4 && a.w > 1) {
    for (int x0 = x_begin; x0 < width; x0 += S * V) {
      conv_strip<CB, S, 4>(a, co0, y, x0, out, stride, pool_row, rows);
    }
    return;
  }
  for (int x0 = x_begin; x0 < width; x0 += S * V) {
    conv_strip<CB, S, 0>(a, co0, y, x0, out, stride, pool_row, rows);
  }
}

template <int S>
void conv_row_any(const ConvImage& a, int cb, int co0, int y, int width, float* out,
                  std::size_t stride, int pool_row, float* rows, int x_begin = 0) {
  switch (cb) {
    case 1:
      return conv_row<1, S>(a, co0, y, width, out, stride, pool_row, rows, x_begin);
    case 2:
      return conv_row<2, S>(a, co0, y, width, out, stride, pool_row, rows, x_begin);
    case 3:
      return conv_row<3, S>(a, co0, y, width, out, stride, pool_row, rows, x_begin);
    case 4:
      return conv_row<4, S>(a, co0, y, width, out, stride, pool_row, rows, x_begin);
#if defined(DVS_SIMD_ARCH_avx512) || defined(DVS_SIMD_ARCH_neon64)
    case 5:
      return conv_row<5, S>(a, co0, y, width, out, stride, pool_row, rows, x_begin);
    case 6:
      return conv_row<6, S>(a, co0, y, width, out, stride, pool_row, rows, x_begin);
    case 7:
      return conv_row<7, S>(a, co0, y, width, out, stride, pool_row, rows, x_begin);
    case 8:
      return conv_row<8, S>(a, co0, y, width, out, stride, pool_row, rows, x_begin);
#endif
    default:
      return;
  }
}

// Full-length strips, then the rest of the row with the shortest strip that covers it (a row
// of 7.5 vectors would otherwise compute 9). A column's sum is the same in any strip.
void conv_row_dispatch(const ConvImage& a, int cb, int co0, int y, int width, float* out,
                       std::size_t stride, int pool_row = -1, float* rows = nullptr) {
  constexpr int full_strip = kMaxStrip * V;
  const int full = width / full_strip * full_strip;
  if (full > 0) {
    conv_row_any<kMaxStrip>(a, cb, co0, y, full, out, stride, pool_row, rows);
  }
  static_assert(kMaxStrip == 3, "one case per strip length below");
  switch ((width - full + V - 1) / V) {
    case 1:
      return conv_row_any<1>(a, cb, co0, y, width, out, stride, pool_row, rows, full);
    case 2:
      return conv_row_any<2>(a, cb, co0, y, width, out, stride, pool_row, rows, full);
    case 3:
      return conv_row_any<3>(a, cb, co0, y, width, out, stride, pool_row, rows, full);
    default:
      return;
  }
}

int min_int(int a, int b) {
  return a < b ? a : b;
}

#if defined(DVS_SIMD_ARCH_avx512)
// k = 4 (the design's pool) at AVX-512: the windows' columns j of 16 windows (64 columns from
// p) gathered into one register by permutes, `pick` = 0, 4, ..., 28 (+ j) in its first 8 lanes.
__m512 columns_of_4(const float* p, __m512i pick) {
  const __m512 lo = _mm512_permutex2var_ps(_mm512_loadu_ps(p), pick, _mm512_loadu_ps(p + 16));
  const __m512 hi = _mm512_permutex2var_ps(_mm512_loadu_ps(p + 32), pick, _mm512_loadu_ps(p + 48));
  return _mm512_shuffle_f32x4(lo, hi, 0x44);  // lanes 0-7 of lo, then lanes 0-7 of hi
}

// Windows [0, 16 * groups) of a row of column maxima: y = ReLU of each window's maximum, 16 at a
// time (one max per column instead of a reduction at every x). Returns the windows done.
int pool_max_groups_of_4(const float* vmax, int ow, float* y) {
  int ox = 0;
  for (; ox + 16 <= ow; ox += 16) {
    __m512i pick = _mm512_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28, 0, 0, 0, 0, 0, 0, 0, 0);
    __m512 best = columns_of_4(vmax + ox * 4, pick);
    for (int j = 1; j < 4; ++j) {
      pick = _mm512_add_epi32(pick, _mm512_set1_epi32(1));
      best = _mm512_max_ps(columns_of_4(vmax + ox * 4, pick), best);
    }
    _mm512_storeu_ps(y + ox, _mm512_max_ps(best, _mm512_setzero_ps()));
  }
  return ox;
}
#endif

// Channels-last path: P pixels of one row x kConvChannelBlock output channels per block.
#if defined(DVS_SIMD_ARCH_avx512)
constexpr int kPixels = 4;
#elif defined(DVS_SIMD_ARCH_sse2)
constexpr int kPixels = 1;
#else
constexpr int kPixels = 3;
#endif
constexpr int kChannelVectors = kConvChannelBlock / V;

template <int P>
void cl_block(const ConvImage& a, const float* xpad, const float* wcl, int coutp, int y, int x0,
              int co0, float* out, int out_w) {
  const int cps = a.w + 2;  // compact padding: scalar reads never over-read
  const std::size_t plane = std::size_t(a.h + 2) * cps;
  const float* bias = wcl + std::size_t(a.cin) * 9 * coutp;
  FloatBatch acc[P][kChannelVectors];
  for (int j = 0; j < kChannelVectors; ++j) {
    const FloatBatch b = FloatBatch::load_unaligned(bias + co0 + j * V);
    for (int p = 0; p < P; ++p) {
      acc[p][j] = b;
    }
  }
  const int ky0 = y == 0 ? 1 : 0;
  const int ky1 = y == a.h - 1 ? 2 : 3;
  const int kx0 = a.w == 1 ? 1 : 0;
  const int kx1 = a.w == 1 ? 2 : 3;
  for (int ci = 0; ci < a.cin; ++ci) {
    const float* xr = xpad + ci * plane + std::size_t(y) * cps + x0;
    for (int ky = ky0; ky < ky1; ++ky) {
      for (int kx = kx0; kx < kx1; ++kx) {
        FloatBatch xv[P];
        for (int p = 0; p < P; ++p) {
          xv[p] = FloatBatch(xr[std::size_t(ky) * cps + p + kx]);
        }
        const float* w = wcl + (std::size_t(ci) * 9 + ky * 3 + kx) * coutp + co0;
        for (int j = 0; j < kChannelVectors; ++j) {
          const FloatBatch wv = FloatBatch::load_unaligned(w + j * V);
          for (int p = 0; p < P; ++p) {
            acc[p][j] = xsimd::fma(xv[p], wv, acc[p][j]);
          }
        }
      }
    }
  }
  for (int p = 0; p < P; ++p) {
    float* o = out + (std::size_t(y) * out_w + x0 + p) * coutp + co0;
    for (int j = 0; j < kChannelVectors; ++j) {
      acc[p][j].store_unaligned(o + j * V);
    }
  }
}
}  // namespace

template <>
void Conv<kLevel>::forward(const ConvImage& a, float* y, bool relu, bool accumulate) {
  const std::size_t plane = std::size_t(a.h) * a.w;
  const FloatBatch zero(0.0f);
  for (int co0 = 0; co0 < a.cout; co0 += kBlock) {
    const int cb = min_int(kBlock, a.cout - co0);
    for (int yy = 0; yy < a.h; ++yy) {
      conv_row_dispatch(a, cb, co0, yy, a.w, a.rowbuf, std::size_t(a.ps));
      for (int c = 0; c < cb; ++c) {
        const float* src = a.rowbuf + std::size_t(c) * a.ps;
        float* dst = y + (co0 + c) * plane + std::size_t(yy) * a.w;
        int x = 0;
        for (; x + V <= a.w; x += V) {
          FloatBatch v = FloatBatch::load_unaligned(src + x);
          if (relu) {
            v = xsimd::select(v > zero, v, zero);
          }
          if (accumulate) {
            v += FloatBatch::load_unaligned(dst + x);
          }
          v.store_unaligned(dst + x);
        }
        for (; x < a.w; ++x) {
          float v = src[x];
          if (relu && !(v > 0.0f)) {
            v = 0.0f;
          }
          dst[x] = accumulate ? dst[x] + v : v;
        }
      }
    }
  }
}

namespace {
// Part `part` of `parts` of the rows a.prefetch names, one 64-byte line at a time. Spread over
// the calls: issued all at once, they would fill the miss queue and stall the loop.
void prefetch_part(const ConvImage& a, int part, int parts) {
  if (a.prefetch == nullptr || a.prefetch_rows <= 0) {
    return;
  }
  const std::int64_t lines_per_row = (a.w + 15) / 16;
  const std::int64_t lines = std::int64_t(a.cin) * a.prefetch_rows * lines_per_row;
  const std::size_t plane = std::size_t(a.h) * a.w;
  for (std::int64_t i = lines * part / parts; i < lines * (part + 1) / parts; ++i) {
    const std::int64_t row = i / lines_per_row;
    const std::int64_t c = row / a.prefetch_rows, r = row % a.prefetch_rows;
    __builtin_prefetch(a.prefetch + c * plane + std::size_t(r) * a.w + (i % lines_per_row) * 16, 0,
                       2);
  }
}

// Inference form of forward_pool (no argmax): the column maxima accumulate in the row buffer
// as the window's rows are computed (see conv_strip), then one pass takes each window's maximum.
void forward_pool_max_only(const ConvImage& a, int k, int py0, int py1, float* y) {
  const int oh = a.h / k, ow = a.w / k;
  const int width = ow * k;
  const std::size_t channel_stride = a.ps;
  const int parts = (py1 - py0) * ((a.cout + kBlock - 1) / kBlock) * k;
  int part = 0;
  for (int py = py0; py < py1; ++py) {
    for (int co0 = 0; co0 < a.cout; co0 += kBlock) {
      const int cb = min_int(kBlock, a.cout - co0);
      for (int r = 0; r < k; ++r) {
        conv_row_dispatch(a, cb, co0, py * k + r, width, a.rowbuf, channel_stride, r);
        prefetch_part(a, part++, parts);
      }
      for (int c = 0; c < cb; ++c) {
        float* vmax = a.rowbuf + c * channel_stride;
        const std::size_t out_off = (std::size_t(co0 + c) * oh + py) * ow;
        int ox0 = 0;
#if defined(DVS_SIMD_ARCH_avx512)
        if (k == 4) {
          ox0 = pool_max_groups_of_4(vmax, ow, y + out_off);
        }
#endif
        const int vec_end = (width + V - 1) / V * V;
        for (int x = vec_end; x < vec_end + k + V; ++x) {
          vmax[x] = 0.0f;
        }
        for (int x = ox0 * k; x < width; x += V) {
          FloatBatch best = FloatBatch::load_unaligned(vmax + x);
          for (int j = 1; j < k; ++j) {
            best = xsimd::max(best, FloatBatch::load_unaligned(vmax + x + j));
          }
          best.store_unaligned(vmax + x);
        }
        for (int ox = ox0; ox < ow; ++ox) {
          const float best = vmax[ox * k];
          y[out_off + ox] = best > 0.0f ? best : 0.0f;
        }
      }
    }
  }
}
}  // namespace

namespace {
// The windows [ox0, ow) of one pooled row from the column maxima vmax and their rows vidx (the
// row buffer of a channel, with k + V floats of room past the last window): y = ReLU of each
// window's maximum, argmax = row * k + column of its first maximum in row-major order (an equal
// column maximum wins only from an earlier row, then the earlier column). In place in vmax and
// vidx: m[x] = max_j vmax[x + j] over increasing x (a vector at x only reads entries at or after
// x), then the entries at the windows' first columns are taken.
void pool_windows_any(float* vmax, float* vidx, int k, int ox0, int ow, float* y,
                      std::uint8_t* argmax) {
  const int width = ow * k;
  const int vec_end = (width + V - 1) / V * V;
  for (int x = vec_end; x < vec_end + k + V; ++x) {
    vmax[x] = 0.0f;
    vidx[x] = 0.0f;
  }
  for (int x = ox0 * k; x < width; x += V) {
    FloatBatch best = FloatBatch::load_unaligned(vmax + x);
    FloatBatch best_r = FloatBatch::load_unaligned(vidx + x);
    FloatBatch best_j(0.0f);
    for (int j = 1; j < k; ++j) {
      const FloatBatch v = FloatBatch::load_unaligned(vmax + x + j);
      const FloatBatch v_r = FloatBatch::load_unaligned(vidx + x + j);
      const auto take = (v > best) | ((v == best) & (v_r < best_r));
      best = xsimd::select(take, v, best);
      best_r = xsimd::select(take, v_r, best_r);
      best_j = xsimd::select(take, FloatBatch(static_cast<float>(j)), best_j);
    }
    best.store_unaligned(vmax + x);
    xsimd::fma(best_r, FloatBatch(static_cast<float>(k)), best_j).store_unaligned(vidx + x);
  }
  for (int ox = ox0; ox < ow; ++ox) {
    const float best = vmax[ox * k];
    y[ox] = best > 0.0f ? best : 0.0f;
    argmax[ox] = static_cast<std::uint8_t>(vidx[ox * k]);
  }
}

#if defined(DVS_SIMD_ARCH_avx512)
// k = 4 (the design's pool), 16 windows at a time: the columns j of 16 windows are gathered
// into one register by permutes (64 columns in 4 registers), so each window is compared once
// per column instead of the whole row being reduced at every x, and 16 outputs and argmax bytes
// are stored at once. Same result and tie rule as pool_windows_any.

void pool_windows(float* vmax, float* vidx, int k, int ow, float* y, std::uint8_t* argmax) {
  if (k != 4) {
    pool_windows_any(vmax, vidx, k, 0, ow, y, argmax);
    return;
  }
  int ox = 0;
  for (; ox + 16 <= ow; ox += 16) {
    const float* m = vmax + ox * 4;
    const float* r = vidx + ox * 4;
    __m512i pick = _mm512_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28, 0, 0, 0, 0, 0, 0, 0, 0);
    __m512 best = columns_of_4(m, pick);
    __m512 best_r = columns_of_4(r, pick);
    __m512 best_j = _mm512_setzero_ps();
    for (int j = 1; j < 4; ++j) {
      pick = _mm512_add_epi32(pick, _mm512_set1_epi32(1));
      const __m512 v = columns_of_4(m, pick);
      const __m512 v_r = columns_of_4(r, pick);
      const __mmask16 take =
          _mm512_cmp_ps_mask(v, best, _CMP_GT_OQ) |
          (_mm512_cmp_ps_mask(v, best, _CMP_EQ_OQ) & _mm512_cmp_ps_mask(v_r, best_r, _CMP_LT_OQ));
      best = _mm512_mask_blend_ps(take, best, v);
      best_r = _mm512_mask_blend_ps(take, best_r, v_r);
      best_j = _mm512_mask_blend_ps(take, best_j, _mm512_set1_ps(static_cast<float>(j)));
    }
    const __m512 zero = _mm512_setzero_ps();
    _mm512_storeu_ps(y + ox,
                     _mm512_mask_blend_ps(_mm512_cmp_ps_mask(best, zero, _CMP_GT_OQ), zero, best));
    const __m512i a = _mm512_cvttps_epi32(_mm512_fmadd_ps(best_r, _mm512_set1_ps(4.0f), best_j));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(argmax + ox), _mm512_cvtepi32_epi8(a));
  }
  if (ox < ow) {
    pool_windows_any(vmax, vidx, k, ox, ow, y, argmax);
  }
}
#else
void pool_windows(float* vmax, float* vidx, int k, int ow, float* y, std::uint8_t* argmax) {
  pool_windows_any(vmax, vidx, k, 0, ow, y, argmax);
}
#endif
}  // namespace

template <>
void Conv<kLevel>::forward_pool(const ConvImage& a, int k, int py0, int py1, float* y,
                                std::uint8_t* argmax) {
  const int oh = a.h / k, ow = a.w / k;
  const int width = ow * k;  // floor mode: columns past the last full window are never read
  if (argmax == nullptr) {
    forward_pool_max_only(a, k, py0, py1, y);
    return;
  }
  // Per channel of the block: the column maxima of the window's rows and the row each came
  // from, kept by the strips as the rows are computed (see conv_strip).
  const std::size_t channel_stride = a.ps;
  float* maxima = a.rowbuf;
  float* from_row = a.rowbuf + std::size_t(kConvMaxBlock) * a.ps;
  const int parts = (py1 - py0) * ((a.cout + kBlock - 1) / kBlock) * k;
  int part = 0;
  for (int py = py0; py < py1; ++py) {
    for (int co0 = 0; co0 < a.cout; co0 += kBlock) {
      const int cb = min_int(kBlock, a.cout - co0);
      for (int r = 0; r < k; ++r) {
        conv_row_dispatch(a, cb, co0, py * k + r, width, maxima, channel_stride, r, from_row);
        prefetch_part(a, part++, parts);
      }
      for (int c = 0; c < cb; ++c) {
        float* vmax = maxima + c * channel_stride;
        float* vidx = from_row + c * channel_stride;
        const std::size_t out_off = (std::size_t(co0 + c) * oh + py) * ow;
        pool_windows(vmax, vidx, k, ow, y + out_off, argmax + out_off);
      }
    }
  }
}

template <>
void Conv<kLevel>::forward_channels_last(const ConvImage& a, const float* x, const float* wcl,
                                         int coutp, int out_h, int out_w, float* out) {
  for (int y = 0; y < out_h; ++y) {
    int x0 = 0;
    for (; x0 + kPixels <= out_w; x0 += kPixels) {
      for (int co0 = 0; co0 < coutp; co0 += kConvChannelBlock) {
        cl_block<kPixels>(a, x, wcl, coutp, y, x0, co0, out, out_w);
      }
    }
    for (; x0 < out_w; ++x0) {
      for (int co0 = 0; co0 < coutp; co0 += kConvChannelBlock) {
        cl_block<1>(a, x, wcl, coutp, y, x0, co0, out, out_w);
      }
    }
  }
}

namespace {
// Output channels per weight-gradient block: the x loads of a row are shared by CO channels.
#if defined(DVS_SIMD_ARCH_avx512) || defined(DVS_SIMD_ARCH_neon64)
constexpr int kGradBlock = 3;
#else
constexpr int kGradBlock = 1;
#endif

template <int CO>
void weight_grad_block(const float* xpad, const float* dypad, int ps, int cin, int h, int w,
                       int co0, float* dweight) {
  const std::size_t plane = std::size_t(h + 2) * ps;
  for (int ci = 0; ci < cin; ++ci) {
    const float* xc = xpad + ci * plane;
    FloatBatch acc[CO][9];
    for (int c = 0; c < CO; ++c) {
      for (int t = 0; t < 9; ++t) {
        acc[c][t] = FloatBatch(0.0f);
      }
    }
    for (int yy = 0; yy < h; ++yy) {
      const float* x0r = xc + std::size_t(yy) * ps;
      const float* dr = dypad + co0 * plane + std::size_t(yy + 1) * ps + 1;
      for (int x = 0; x < w; x += V) {
        FloatBatch d[CO];
        for (int c = 0; c < CO; ++c) {
          d[c] = FloatBatch::load_unaligned(dr + c * plane + x);  // zeros past w
        }
        for (int ky = 0; ky < 3; ++ky) {
          for (int kx = 0; kx < 3; ++kx) {
            const FloatBatch xv = FloatBatch::load_unaligned(x0r + std::size_t(ky) * ps + x + kx);
            for (int c = 0; c < CO; ++c) {
              acc[c][ky * 3 + kx] = xsimd::fma(d[c], xv, acc[c][ky * 3 + kx]);
            }
          }
        }
      }
    }
    for (int c = 0; c < CO; ++c) {
      float* dw = dweight + (std::size_t(co0 + c) * cin + ci) * 9;
      for (int t = 0; t < 9; ++t) {
        dw[t] += xsimd::hadd(acc[c][t]);
      }
    }
  }
}
}  // namespace

template <>
void Conv<kLevel>::weight_grad(const float* xpad, const float* dypad, int ps, int cin, int cout,
                               int h, int w, float* dweight, float* dbias) {
  const std::size_t plane = std::size_t(h + 2) * ps;
  if (dbias) {
    for (int co = 0; co < cout; ++co) {
      FloatBatch sum(0.0f);
      for (int yy = 0; yy < h; ++yy) {
        const float* r = dypad + co * plane + std::size_t(yy + 1) * ps + 1;
        for (int x = 0; x < w; x += V) {
          sum += FloatBatch::load_unaligned(r + x);  // zeros past w
        }
      }
      dbias[co] += xsimd::hadd(sum);
    }
  }
  if (!dweight) {
    return;
  }
  int co0 = 0;
  for (; co0 + kGradBlock <= cout; co0 += kGradBlock) {
    weight_grad_block<kGradBlock>(xpad, dypad, ps, cin, h, w, co0, dweight);
  }
  for (; co0 < cout; ++co0) {
    weight_grad_block<1>(xpad, dypad, ps, cin, h, w, co0, dweight);
  }
}

}  // namespace dvs::engine::kernels
