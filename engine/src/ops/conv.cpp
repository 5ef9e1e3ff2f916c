#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include "dvs/engine/ops/conv.hpp"
#include "dvs/engine/simd/dispatch.hpp"
#include "fault.hpp"
#include "kernels.hpp"

namespace dvs::engine::ops {
namespace {

// Row stride of the zero-bordered copies: room for the border, a whole over-reading strip, and a
// multiple of 16 floats so rows start on cache lines.
int padded_stride(int w) {
  return (w + 2 + 15) / 16 * 16 + 64;
}
std::size_t padded_plane(const Conv3x3Shape& s) {
  return std::size_t(s.h + 2) * padded_stride(s.w);
}
std::size_t rowbuf_floats(const Conv3x3Shape& s) {
  return std::size_t(kernels::kConvRowBufRows) * padded_stride(s.w);
}

// Copies `channels` planes of h x w into the zero-bordered layout; only the border and the row
// tails are cleared, the interior is overwritten.
void pad_planes(const float* src, int channels, int h, int w, float* dst) {
  const int ps = padded_stride(w);
  const std::size_t plane = std::size_t(h + 2) * ps;
  for (int c = 0; c < channels; ++c) {
    float* p = dst + c * plane;
    std::memset(p, 0, std::size_t(ps) * sizeof(float));
    std::memset(p + std::size_t(h + 1) * ps, 0, std::size_t(ps) * sizeof(float));
    for (int y = 0; y < h; ++y) {
      float* row = p + std::size_t(y + 1) * ps;
      row[0] = 0.0f;
      std::memcpy(row + 1, src + (std::size_t(c) * h + y) * w, std::size_t(w) * sizeof(float));
      std::memset(row + 1 + w, 0, std::size_t(ps - 1 - w) * sizeof(float));
    }
  }
}

// The zero-bordered rows [row0, row0 + rows) of every channel into dst [channels][rows][ps], as
// far as the edge strips read them (the others read the image, ConvImage::x): the padded
// columns [0, kConvMaxStripFloats + 2) and [w - kConvMaxStripFloats, ps); the middle of a wide
// row is left unwritten.
void pad_row_edges(const float* src, int channels, int h, int w, int row0, int rows, float* dst) {
  const int ps = padded_stride(w);
  constexpr int m = kernels::kConvMaxStripFloats;
  const int left = std::min(w, m + 1);          // image columns [0, left)
  const int right = std::max(left, w - m - 1);  // and [right, w)
  for (int c = 0; c < channels; ++c) {
    for (int r = 0; r < rows; ++r) {
      float* row = dst + (std::size_t(c) * rows + r) * ps;
      const int iy = row0 + r - 1;  // image row
      if (iy < 0 || iy >= h) {
        std::memset(row, 0, std::size_t(ps) * sizeof(float));
        continue;
      }
      const float* in = src + (std::size_t(c) * h + iy) * w;
      row[0] = 0.0f;
      std::memcpy(row + 1, in, std::size_t(left) * sizeof(float));
      std::memcpy(row + 1 + right, in + right, std::size_t(w - right) * sizeof(float));
      std::memset(row + 1 + w, 0, std::size_t(ps - 1 - w) * sizeof(float));
    }
  }
}

// The channels-last path reads scalars, so its border needs no over-read margin: [c][h+2][w+2].
void pad_compact(const float* src, int channels, int h, int w, float* dst) {
  const int cps = w + 2;
  std::memset(dst, 0, std::size_t(channels) * (h + 2) * cps * sizeof(float));
  for (int c = 0; c < channels; ++c) {
    for (int y = 0; y < h; ++y) {
      std::memcpy(dst + (std::size_t(c) * (h + 2) + y + 1) * cps + 1,
                  src + (std::size_t(c) * h + y) * w, std::size_t(w) * sizeof(float));
    }
  }
}

constexpr int kBandFloats = 1 << 16;  // 256 KiB of padded input rows per band

void check(const Conv3x3Shape& s) {
  if (s.n < 0 || s.cin <= 0 || s.cout <= 0 || s.h <= 0 || s.w <= 0) {
    throw std::invalid_argument("conv3x3: bad shape n=" + std::to_string(s.n) + " cin=" +
                                std::to_string(s.cin) + " cout=" + std::to_string(s.cout) +
                                " h=" + std::to_string(s.h) + " w=" + std::to_string(s.w));
  }
}

int channels_last_stride(int cout) {
  return (cout + kernels::kConvChannelBlock - 1) / kernels::kConvChannelBlock *
         kernels::kConvChannelBlock;
}

}  // namespace

bool conv3x3_prefers_channels_last(const Conv3x3Shape& s) {
  return s.w < 16;
}

std::size_t conv3x3_channels_last_floats(const Conv3x3Shape& s) {
  return (std::size_t(s.cin) * 9 + 1) * channels_last_stride(s.cout);
}

void conv3x3_pack_channels_last(const Conv3x3Shape& s, const float* weight, const float* bias,
                                float* out) {
  const int cp = channels_last_stride(s.cout);
  std::memset(out, 0, conv3x3_channels_last_floats(s) * sizeof(float));
  for (int co = 0; co < s.cout; ++co) {
    for (int ci = 0; ci < s.cin; ++ci) {
      for (int t = 0; t < 9; ++t) {
        out[(std::size_t(ci) * 9 + t) * cp + co] = weight[(std::size_t(co) * s.cin + ci) * 9 + t];
      }
    }
    out[std::size_t(s.cin) * 9 * cp + co] = bias ? bias[co] : 0.0f;
  }
}

std::size_t conv3x3_scratch_floats(const Conv3x3Shape& s) {
  return std::size_t(s.cin) * padded_plane(s) + rowbuf_floats(s) +
         std::size_t(s.h) * s.w * channels_last_stride(s.cout);
}

namespace {
float* channels_last_out(const Conv3x3Shape& s, float* scratch) {
  return scratch + std::size_t(s.cin) * padded_plane(s) + rowbuf_floats(s);
}
}  // namespace

void conv3x3_forward(const Conv3x3Shape& s, const float* x, const float* weight, const float* bias,
                     float* y, bool relu, float* scratch, simd::Level level,
                     const float* channels_last) {
  check(s);
  float* xpad = scratch;
  const kernels::ConvImage img{xpad,
                               padded_stride(s.w),
                               s.cin,
                               s.cout,
                               s.h,
                               s.w,
                               weight,
                               bias,
                               xpad + std::size_t(s.cin) * padded_plane(s),
                               0,
                               s.h + 2};
  const bool cl = channels_last != nullptr && conv3x3_prefers_channels_last(s);
  const int cp = channels_last_stride(s.cout);
  float* out = channels_last_out(s, scratch);
  const std::size_t pixels = std::size_t(s.h) * s.w;
  for (int n = 0; n < s.n; ++n) {
    const float* xn = x + std::size_t(n) * s.cin * pixels;
    float* yn = y + std::size_t(n) * s.cout * pixels;
    if (!cl) {
      pad_planes(xn, s.cin, s.h, s.w, xpad);
      simd::with_level(level,
                       [&](auto l) { kernels::Conv<l.value>::forward(img, yn, relu, false); });
      continue;
    }
    pad_compact(xn, s.cin, s.h, s.w, xpad);
    simd::with_level(level, [&](auto l) {
      kernels::Conv<l.value>::forward_channels_last(img, xpad, channels_last, cp, s.h, s.w, out);
    });
    for (int co = 0; co < s.cout; ++co) {
      for (std::size_t p = 0; p < pixels; ++p) {
        const float v = out[p * cp + co];
        yn[co * pixels + p] = (relu && !(v > 0.0f)) ? 0.0f : v;
      }
    }
  }
}

void conv3x3_relu_maxpool_forward(const Conv3x3Shape& s, int k, const float* x, const float* weight,
                                  const float* bias, float* y, std::uint8_t* argmax, float* scratch,
                                  simd::Level level, const float* channels_last) {
  check(s);
  if (k < 1 || k > kernels::kConvMaxPool || k > s.h || k > s.w) {
    throw std::invalid_argument("conv3x3_relu_maxpool: pool size " + std::to_string(k) +
                                " must be in [1, 16] and fit the " + std::to_string(s.h) + "x" +
                                std::to_string(s.w) + " image");
  }
  float* xpad = scratch;
  kernels::ConvImage img{xpad,
                         padded_stride(s.w),
                         s.cin,
                         s.cout,
                         s.h,
                         s.w,
                         weight,
                         bias,
                         xpad + std::size_t(s.cin) * padded_plane(s),
                         0,
                         s.h + 2};
  const std::size_t out_image = std::size_t(s.cout) * (s.h / k) * (s.w / k);
  const int oh = s.h / k;
  // Bands of pooled rows whose padded input rows stay in L2 (a whole padded copy of a large
  // image would go through memory twice).
  const int ps = padded_stride(s.w);
  const int band = std::max(1, (kBandFloats / (s.cin * ps) - 2) / k);
  for (int n = 0; n < s.n; ++n) {
    const float* xn = x + std::size_t(n) * s.cin * s.h * s.w;
    float* yn = y + n * out_image;
    std::uint8_t* an = argmax ? argmax + n * out_image : nullptr;
    if (channels_last == nullptr || !conv3x3_prefers_channels_last(s)) {
      img.x = xn;  // the strips away from the edges read it: only the edges are copied
      for (int py0 = 0; py0 < oh; py0 += band) {
        const int py1 = std::min(oh, py0 + band);
        img.row0 = py0 * k;
        img.rows = (py1 - py0) * k + 2;
        // The next band's new image rows come from memory (the flow of every step is read
        // once): fetched while this band computes, not when its edges are copied.
        const int next0 = py1 * k + 1, next1 = std::min(s.h, std::min(oh, py1 + band) * k + 1);
        img.prefetch = next1 > next0 ? xn + std::size_t(next0) * s.w : nullptr;
        img.prefetch_rows = next1 - next0;
        pad_row_edges(xn, s.cin, s.h, s.w, img.row0, img.rows, xpad);
        simd::with_level(
            level, [&](auto l) { kernels::Conv<l.value>::forward_pool(img, k, py0, py1, yn, an); });
      }
      continue;
    }

    // Only the pixels that some window covers (floor mode drops the rest).
    const int oh = s.h / k, ow = s.w / k, cw = ow * k;
    const int cp = channels_last_stride(s.cout);
    float* out = channels_last_out(s, scratch);
    pad_compact(xn, s.cin, s.h, s.w, xpad);
    simd::with_level(level, [&](auto l) {
      kernels::Conv<l.value>::forward_channels_last(img, xpad, channels_last, cp, oh * k, cw, out);
    });
    for (int co = 0; co < s.cout; ++co) {
      for (int oy = 0; oy < oh; ++oy) {
        for (int ox = 0; ox < ow; ++ox) {
          float best = out[(std::size_t(oy * k) * cw + ox * k) * cp + co];
          int best_i = 0;
          for (int ky = 0; ky < k; ++ky) {
            for (int kx = 0; kx < k; ++kx) {
              const float v = out[(std::size_t(oy * k + ky) * cw + ox * k + kx) * cp + co];
              if (v > best) {
                best = v;
                best_i = ky * k + kx;
              }
            }
          }
          const std::size_t o = (std::size_t(co) * oh + oy) * ow + ox;
          yn[o] = best > 0.0f ? best : 0.0f;
          if (an) {
            an[o] = static_cast<std::uint8_t>(best_i);
          }
        }
      }
    }
  }
}

namespace {
// Four input channels at AVX-512: a pooled row's input rows are copied channels-last once, and
// each winner's neighbourhood row is then one 16-float vector instead of four 4-float ones.
bool channels_last4_pays(const Conv3x3Shape& s, simd::Level level) {
  return s.cin == 4 && level == simd::Level::kAvx512;
}
std::size_t channels_last4_floats(const Conv3x3Shape& s) {
  return std::size_t(kernels::kConvMaxPool + 2) * s.w * 4;
}
// Eight input channels at AVX-512 (the second conv): the same copy of x for the weight
// gradient, and the input gradient summed channels-last in a band of a pooled row's rows (a
// winner's neighbourhood row is 2 vectors, not 8 of 4 floats), added to dx when a later band
// can no longer reach those rows.
bool channels_last8_pays(const Conv3x3Shape& s, simd::Level level) {
  return s.cin == 8 && level == simd::Level::kAvx512;
}
std::size_t channels_last8_floats(const Conv3x3Shape& s) {
  return std::size_t(kernels::kConvMaxPool + 2) * s.w * 8;
}
}  // namespace

std::size_t conv3x3_relu_maxpool_backward_scratch_floats(const Conv3x3Shape& s) {
  // A list bounds the windows of one pooled row, plus the vector a kernel may store past its end.
  const std::size_t row = std::size_t(s.w) + kernels::kConvListSlack;
  return 2 * std::size_t(s.cout) * s.cin * 12 + 4 * row + 3 * 256 +
         (s.cin == 4 ? channels_last4_floats(s) : 0) +
         (s.cin == 8 ? 2 * channels_last8_floats(s) + std::size_t(s.cout) * 96 : 0);
}

namespace {
// The parts of conv3x3_relu_maxpool_backward's scratch (see ..._scratch_floats).
struct PoolBackwardScratch {
  float* wrows;       // [cout][cin][3][4]: the weight rows padded to 4 taps
  float* acc;         // [cout][cin][3][4]: the weight gradient as the kernels sum it
  float* gl;          // interior winners of one pooled row: gradient,
  std::uint32_t* at;  // offset of the neighbourhood,
  float* gb;          // border winners: gradient,
  std::uint32_t* pb;  // pixel
  std::int32_t* wy;   // per argmax value: the winner's row in its window,
  std::int32_t* wx;   // column,
  std::int32_t* wo;   // offset from the window's corner
  float* xcl;         // [k + 2][w][4] (cl4), [k + 2][w][8] (cl8)
  float* dxcl;        // [k + 2][w][8] (cl8), else null
  float* wcl;         // [cout][3][4][8] (cl8), else null
};

PoolBackwardScratch carve_pool_backward_scratch(const Conv3x3Shape& s, float* scratch, bool cl8) {
  PoolBackwardScratch b{};
  const std::size_t wsize = std::size_t(s.cout) * s.cin * 12;
  const std::size_t list = std::size_t(s.w) + kernels::kConvListSlack;
  b.wrows = scratch;
  b.acc = b.wrows + wsize;
  b.gl = b.acc + wsize;
  b.at = reinterpret_cast<std::uint32_t*>(b.gl + list);
  b.gb = b.gl + 2 * list;
  b.pb = reinterpret_cast<std::uint32_t*>(b.gl + 3 * list);
  b.wy = reinterpret_cast<std::int32_t*>(b.gl + 4 * list);
  b.wx = b.wy + 256;
  b.wo = b.wx + 256;
  b.xcl = reinterpret_cast<float*>(b.wo + 256);
  b.dxcl = cl8 ? b.xcl + channels_last8_floats(s) : nullptr;
  b.wcl = cl8 ? b.dxcl + channels_last8_floats(s) : nullptr;
  return b;
}

// The winner's row and column inside its window, and its offset from the window's corner, per
// argmax value (no division per window).
void fill_winner_tables(int k, int w, const PoolBackwardScratch& b) {
  for (int a = 0; a < k * k; ++a) {
    b.wy[a] = a / k;
    b.wx[a] = a % k;
    b.wo[a] = (a / k) * w + a % k;
  }
}

// The 3-tap weight rows as rows of 4 (the 4th zero): [cout][cin][3][4].
void pad_weight_rows(const Conv3x3Shape& s, const float* weight, float* wrows) {
  for (std::size_t i = 0; i < std::size_t(s.cout) * s.cin; ++i) {
    for (int ky = 0; ky < 3; ++ky) {
      for (int j = 0; j < 4; ++j) {
        wrows[i * 12 + ky * 4 + j] = j < 3 ? weight[i * 9 + ky * 3 + j] : 0.0f;
      }
    }
  }
}

// Eight input channels: the padded rows channels-last, [cout][3][4][8].
void pack_weights_channels_last8(const Conv3x3Shape& s, const float* weight, float* wcl) {
  for (int co = 0; co < s.cout; ++co) {
    for (int ky = 0; ky < 3; ++ky) {
      for (int j = 0; j < 4; ++j) {
        for (int ci = 0; ci < 8; ++ci) {
          wcl[co * 96 + ky * 32 + j * 8 + ci] =
              j < 3 ? weight[(std::size_t(co) * 8 + ci) * 9 + ky * 3 + j] : 0.0f;
        }
      }
    }
  }
}

// The next pooled row's new input rows, one cache line at a time: training reads x here from
// memory a second time (it is the flow of every step for the first conv), and the winners'
// scattered reads of k rows of every channel defeat the hardware prefetcher. The lines are
// spread over the output channels' passes (part of parts): all at once, they fill the miss
// queue and the loop stalls on its own prefetches.
struct NextRowsPrefetch {
  const float* xn;
  const float* dxn;
  std::size_t plane;
  int w, next0, next1, lines_per_row, lines;

  NextRowsPrefetch(const float* xn_, const float* dxn_, std::size_t plane_, int cin, int h, int w_,
                   int k, int oy)
      : xn(xn_),
        dxn(dxn_),
        plane(plane_),
        w(w_),
        next0((oy + 1) * k + 1),
        next1(std::min(h, (oy + 1) * k + k + 1)),
        lines_per_row((w_ + 15) / 16),
        lines(next1 > next0 ? cin * (next1 - next0) * lines_per_row : 0) {}

  void part(int part, int parts) const {
    for (int i = lines * part / parts; i < lines * (part + 1) / parts; ++i) {
      const int row = i / lines_per_row;
      const std::size_t off = std::size_t(row / (next1 - next0)) * plane +
                              std::size_t(next0 + row % (next1 - next0)) * w +
                              std::size_t(i % lines_per_row) * 16;
      __builtin_prefetch(xn + off);
      if (dxn) {
        __builtin_prefetch(dxn + off, 1);
      }
    }
  }
};

// The winners of pooled row oy of one output channel (y, dy, argmax at that row's first
// window) with a gradient: those away from the border as neighbourhood offsets (at, gl), the
// others as pixels (pb, gb); *bsum += every gradient. Returns {interior count, border count}.
std::pair<int, int> list_row_winners(const float* y, const float* dy, const std::uint8_t* argmax,
                                     int oy, int k, int h, int w, int ow,
                                     const PoolBackwardScratch& b, float* bsum, simd::Level level) {
  int count = 0, border = 0;
  // Windows wholly inside rows [1, h-2] and columns [1, w-3] need no test of their winner.
  const bool inner_row = oy * k >= 1 && oy * k + k + 1 <= h;
  const int lo = inner_row ? std::min(1, ow) : ow;
  const int hi = inner_row ? std::max(lo, std::min(ow, (w - 2) / k)) : ow;
  const std::uint32_t corner = static_cast<std::uint32_t>((oy * k - 1) * w - 1);
  auto any_window = [&](int ox) {
    if (!(y[ox] > 0.0f) || dy[ox] == 0.0f) {
      return;
    }
    const int a = argmax[ox];
    const int yy = oy * k + b.wy[a], xx = ox * k + b.wx[a];  // the window's winner
    *bsum += dy[ox];
    if (yy >= 1 && yy + 1 < h && xx >= 1 && xx + 2 < w) {
      b.at[count] = static_cast<std::uint32_t>((yy - 1) * w + xx - 1);
      b.gl[count++] = dy[ox];
    } else {
      b.pb[border] = static_cast<std::uint32_t>(yy * w + xx);
      b.gb[border++] = dy[ox];
    }
  };
  for (int ox = 0; ox < lo; ++ox) {
    any_window(ox);
  }
  if (hi > lo) {
    simd::with_level(level, [&](auto l) {
      count += kernels::Conv<l.value>::winner_list(y, dy, argmax, lo, hi, k, corner, b.wo,
                                                   b.at + count, b.gl + count, bsum);
    });
  }
  for (int ox = hi; ox < ow; ++ox) {
    any_window(ox);
  }
  return {count, border};
}

// The border winners' gradients, bounds-checked: the weight gradient into acc_co ([cin][3][4])
// and, when bdx is set, the input gradient at bdx[pix * pix_step + ci * ci_step].
void add_border_winners(const std::uint32_t* pb, const float* gb, int border, int cin, int h, int w,
                        std::size_t plane, const float* xn, const float* wc, float* acc_co,
                        float* bdx, std::size_t pix_step, std::size_t ci_step) {
  for (int b = 0; b < border; ++b) {
    const int yy = static_cast<int>(pb[b] / std::uint32_t(w));
    const int xx = static_cast<int>(pb[b] % std::uint32_t(w));
    const float g = gb[b];
    for (int ky = 0; ky < 3; ++ky) {
      const int iy = yy + ky - 1;
      if (iy < 0 || iy >= h) {
        continue;
      }
      for (int kx = 0; kx < 3; ++kx) {
        const int ix = xx + kx - 1;
        if (ix < 0 || ix >= w) {
          continue;
        }
        const std::size_t pix = std::size_t(iy) * w + ix;
        for (int ci = 0; ci < cin; ++ci) {
          acc_co[ci * 12 + ky * 4 + kx] += g * xn[ci * plane + pix];
          if (bdx) {
            bdx[pix * pix_step + ci * ci_step] += g * wc[ci * 12 + ky * 4 + kx];
          }
        }
      }
    }
  }
}

// dweight [cout][cin][9] += the 3 taps of each padded row of acc.
void fold_weight_gradient(const Conv3x3Shape& s, const float* acc, float* dweight) {
  for (std::size_t i = 0; i < std::size_t(s.cout) * s.cin; ++i) {
    for (int ky = 0; ky < 3; ++ky) {
      for (int kx = 0; kx < 3; ++kx) {
        dweight[i * 9 + ky * 3 + kx] += acc[i * 12 + ky * 4 + kx];
      }
    }
  }
}
}  // namespace

// Each nonzero pooled gradient g at winner (yy, xx) adds g * x[ci][yy-1..yy+1][xx-1..xx+1] to
// dweight[co][ci] and g * weight[co][ci] to dx[ci] around (yy, xx). One pooled row at a time
// (its k + 2 input rows of every channel stay in L1 while each output channel's winners are
// visited), per output channel the winners away from the border (their 3x3 neighbourhood and
// one column more inside the image) go to the kernels, which treat a 3-tap row as a row of 4
// (the weight rows zero-padded, the 4th x column accumulated and dropped); the few on the
// border take a bounds-checked loop. Neither reads more of x than those neighbourhoods: no
// padded copy of the image. The winner's row and column inside its window come from tables
// (no division per window).
void conv3x3_relu_maxpool_backward(const Conv3x3Shape& s, int k, const float* x,
                                   const float* weight, const float* y, const float* dy,
                                   const std::uint8_t* argmax, float* dx, float* dweight,
                                   float* dbias, float* scratch, simd::Level level) {
  check(s);
  if (k < 1 || k > kernels::kConvMaxPool || k > s.h || k > s.w) {
    throw std::invalid_argument("conv3x3_relu_maxpool_backward: pool size " + std::to_string(k) +
                                " does not fit the " + std::to_string(s.h) + "x" +
                                std::to_string(s.w) + " image");
  }
  // Locals, not s's members: the stores through the lists may alias an int, so the compiler
  // would reload those in every iteration.
  const int h = s.h, w = s.w, cin = s.cin;
  const int oh = h / k, ow = w / k;
  const std::size_t plane = std::size_t(h) * w;
  const bool cl4 = dweight != nullptr && channels_last4_pays(s, level);
  const bool cl8 = channels_last8_pays(s, level);
  const PoolBackwardScratch b = carve_pool_backward_scratch(s, scratch, cl8);
  float* const xcl = b.xcl;
  float* const dxcl = b.dxcl;
  fill_winner_tables(k, s.w, b);
  if (dx) {
    pad_weight_rows(s, weight, b.wrows);
  }
  if (cl8 && dx) {
    pack_weights_channels_last8(s, weight, b.wcl);
  }
  std::memset(b.acc, 0, std::size_t(s.cout) * s.cin * 12 * sizeof(float));
  const std::size_t pooled_plane = std::size_t(oh) * ow;
  for (int n = 0; n < s.n; ++n) {
    const float* xn = x + std::size_t(n) * s.cin * plane;
    float* dxn = dx ? dx + std::size_t(n) * s.cin * plane : nullptr;
    // Rows [band0, band1) of this image's input gradient are in dxcl (cl8 with dx).
    int band0 = 0, band1 = 0;
    // By value: a local captured by reference escapes, and the hot loop's stores through the
    // winner lists would then reload it (measured: the first conv's backward 3 % slower).
    auto flush_band = [dxcl, h, w, dxn, level](int r0, int r1) {
      simd::with_level(level, [=](auto l) {
        kernels::Conv<l.value>::unpack_add_rows_channels_last8(dxcl, h, w, r0, r1 - r0, dxn);
      });
    };
    for (int oy = 0; oy < oh; ++oy) {
      const NextRowsPrefetch prefetch(xn, dxn, plane, cin, h, w, k, oy);
      // The rows that this pooled row's interior winners read (yy - 1 .. yy + 1).
      const int cl_r0 = std::max(0, oy * k - 1), cl_r1 = std::min(h, oy * k + k + 1);
      if (cl4) {
        simd::with_level(level, [&](auto l) {
          kernels::Conv<l.value>::pack_rows_channels_last4(xn, h, w, cl_r0, cl_r1 - cl_r0, xcl);
        });
      }
      if (cl8 && dweight) {
        simd::with_level(level, [&](auto l) {
          kernels::Conv<l.value>::pack_rows_channels_last8(xn, h, w, cl_r0, cl_r1 - cl_r0, xcl);
        });
      }
      if (cl8 && dxn) {
        // Rows above this band are final; the rows it shares with the last band move up.
        const int kept = std::max(0, band1 - cl_r0);
        if (cl_r0 > band0) {
          flush_band(band0, std::min(cl_r0, band1));
          if (kept > 0) {
            std::memmove(dxcl, dxcl + std::size_t(cl_r0 - band0) * w * 8,
                         std::size_t(kept) * w * 8 * sizeof(float));
          }
        }
        std::memset(dxcl + std::size_t(kept) * w * 8, 0,
                    std::size_t(cl_r1 - cl_r0 - kept) * w * 8 * sizeof(float));
        band0 = cl_r0;
        band1 = cl_r1;
      }
      for (int co = 0; co < s.cout; ++co) {
        prefetch.part(co, s.cout);
        const std::size_t base =
            (std::size_t(n) * s.cout + co) * pooled_plane + std::size_t(oy) * ow;
        float* acc_co = b.acc + std::size_t(co) * s.cin * 12;
        const float* wc = b.wrows + std::size_t(co) * s.cin * 12;
        float bsum = 0.0f;
        // Plain ints, not a structured binding: clang 14 (the fuzz stage) cannot capture a
        // binding in the lambda below.
        const std::pair<int, int> winners =
            list_row_winners(y + base, dy + base, argmax + base, oy, k, h, w, ow, b, &bsum, level);
        const int count = winners.first;
        const int border = winners.second;
        if (dbias) {
          dbias[co] += bsum;
        }
        if (count > 0) {
          simd::with_level(level, [&](auto l) {
            using K = kernels::Conv<l.value>;
            const auto band_base = static_cast<std::uint32_t>(cl_r0 * w);
            if (cl4) {
              K::sparse_weight_grad_cl4(xcl, w, band_base, b.at, b.gl, count, acc_co);
            } else if (cl8 && dweight) {
              K::sparse_weight_grad_cl8(xcl, w, band_base, b.at, b.gl, count, acc_co);
            } else if (dweight) {
              K::sparse_weight_grad(s.cin, plane, s.w, xn, b.at, b.gl, count, acc_co);
            }
            if (dxn && cl8) {
              K::sparse_input_grad_cl8(dxcl, w, band_base, b.at, b.gl, count, b.wcl + co * 96);
            } else if (dxn) {
              K::sparse_input_grad(s.cin, plane, s.w, dxn, b.at, b.gl, count, wc);
            }
          });
        }
        // The border winners' input gradient: into the band (cl8) or dx, one addressing rule.
        float* bdx = dxn == nullptr ? nullptr : cl8 ? dxcl - std::ptrdiff_t(cl_r0) * w * 8 : dxn;
        add_border_winners(b.pb, b.gb, border, cin, h, w, plane, xn, wc, acc_co, bdx, cl8 ? 8 : 1,
                           cl8 ? 1 : plane);
      }
    }
    if (cl8 && dxn && band1 > band0) {
      flush_band(band0, band1);
    }
  }
  if (dweight) {
    fold_weight_gradient(s, b.acc, dweight);
    fault::negate_if("conv_pool_weights", dweight, s.weight_numel());
  }
  if (dx) {
    fault::negate_if("conv_pool_input", dx, s.in_numel());
  }
}

namespace {
// Direct backward for narrow images: per nonzero output gradient, the taps that stay inside.
void conv3x3_backward_direct(const Conv3x3Shape& s, const float* x, const float* weight,
                             const float* dy, float* dx, float* dweight, float* dbias) {
  const std::size_t plane = std::size_t(s.h) * s.w;
  for (int n = 0; n < s.n; ++n) {
    const float* xn = x + std::size_t(n) * s.cin * plane;
    float* dxn = dx ? dx + std::size_t(n) * s.cin * plane : nullptr;
    for (int co = 0; co < s.cout; ++co) {
      const float* dyp = dy + (std::size_t(n) * s.cout + co) * plane;
      float bsum = 0.0f;
      for (int yy = 0; yy < s.h; ++yy) {
        const int ky0 = yy == 0 ? 1 : 0, ky1 = yy == s.h - 1 ? 2 : 3;
        for (int xx = 0; xx < s.w; ++xx) {
          const float g = dyp[std::size_t(yy) * s.w + xx];
          if (g == 0.0f) {
            continue;
          }
          bsum += g;
          const int kx0 = xx == 0 ? 1 : 0, kx1 = xx == s.w - 1 ? 2 : 3;
          for (int ci = 0; ci < s.cin; ++ci) {
            const std::size_t woff = (std::size_t(co) * s.cin + ci) * 9;
            const std::size_t xoff = std::size_t(ci) * plane;
            for (int ky = ky0; ky < ky1; ++ky) {
              const std::size_t row = xoff + std::size_t(yy + ky - 1) * s.w;
              for (int kx = kx0; kx < kx1; ++kx) {
                const std::size_t xi = row + std::size_t(xx + kx - 1);
                if (dweight) {
                  dweight[woff + ky * 3 + kx] += g * xn[xi];
                }
                if (dxn) {
                  dxn[xi] += g * weight[woff + ky * 3 + kx];
                }
              }
            }
          }
        }
      }
      if (dbias) {
        dbias[co] += bsum;
      }
    }
  }
}
}  // namespace

std::size_t conv3x3_backward_scratch_floats(const Conv3x3Shape& s) {
  const Conv3x3Shape t{1, s.cout, s.cin, s.h, s.w};
  return std::size_t(s.cin + s.cout) * padded_plane(s) + rowbuf_floats(s) + t.weight_numel();
}

void conv3x3_backward(const Conv3x3Shape& s, const float* x, const float* weight, const float* dy,
                      float* dx, float* dweight, float* dbias, float* scratch, simd::Level level) {
  check(s);
  if (conv3x3_prefers_channels_last(s)) {
    conv3x3_backward_direct(s, x, weight, dy, dx, dweight, dbias);
    fault::negate_if("conv_weights", dweight, s.weight_numel());
    return;
  }
  const int ps = padded_stride(s.w);
  float* xpad = scratch;
  float* dypad = xpad + std::size_t(s.cin) * padded_plane(s);
  float* rowbuf = dypad + std::size_t(s.cout) * padded_plane(s);
  float* wt = rowbuf + rowbuf_floats(s);
  // dx is the convolution of dy with the weights flipped in space and transposed in channels.
  for (int co = 0; co < s.cout; ++co) {
    for (int ci = 0; ci < s.cin; ++ci) {
      for (int t = 0; t < 9; ++t) {
        wt[(std::size_t(ci) * s.cout + co) * 9 + (8 - t)] =
            weight[(std::size_t(co) * s.cin + ci) * 9 + t];
      }
    }
  }
  const kernels::ConvImage transposed{dypad, ps,      s.cout, s.cin, s.h,    s.w,
                                      wt,    nullptr, rowbuf, 0,     s.h + 2};
  const std::size_t in_image = std::size_t(s.cin) * s.h * s.w;
  const std::size_t out_image = std::size_t(s.cout) * s.h * s.w;
  for (int n = 0; n < s.n; ++n) {
    pad_planes(dy + n * out_image, s.cout, s.h, s.w, dypad);
    if (dx) {
      simd::with_level(level, [&](auto l) {
        kernels::Conv<l.value>::forward(transposed, dx + n * in_image, false, true);
      });
    }
    if (dweight || dbias) {
      pad_planes(x + n * in_image, s.cin, s.h, s.w, xpad);
      simd::with_level(level, [&](auto l) {
        kernels::Conv<l.value>::weight_grad(xpad, dypad, ps, s.cin, s.cout, s.h, s.w, dweight,
                                            dbias);
      });
    }
  }
  fault::negate_if("conv_weights", dweight, s.weight_numel());
}

}  // namespace dvs::engine::ops
