#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "dvs/engine/ops/conv.hpp"
#include "dvs/engine/simd/dispatch.hpp"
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

// Padded rows [row0, row0 + rows) of every channel into dst [channels][rows][ps].
void pad_rows(const float* src, int channels, int h, int w, int row0, int rows, float* dst) {
  const int ps = padded_stride(w);
  for (int c = 0; c < channels; ++c) {
    for (int r = 0; r < rows; ++r) {
      float* row = dst + (std::size_t(c) * rows + r) * ps;
      const int iy = row0 + r - 1;  // image row
      if (iy < 0 || iy >= h) {
        std::memset(row, 0, std::size_t(ps) * sizeof(float));
        continue;
      }
      row[0] = 0.0f;
      std::memcpy(row + 1, src + (std::size_t(c) * h + iy) * w, std::size_t(w) * sizeof(float));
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
      for (int py0 = 0; py0 < oh; py0 += band) {
        const int py1 = std::min(oh, py0 + band);
        img.row0 = py0 * k;
        img.rows = (py1 - py0) * k + 2;
        pad_rows(xn, s.cin, s.h, s.w, img.row0, img.rows, xpad);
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

std::size_t conv3x3_backward_scratch_floats(const Conv3x3Shape& s) {
  const Conv3x3Shape t{1, s.cout, s.cin, s.h, s.w};
  return std::size_t(s.cin + s.cout) * padded_plane(s) + rowbuf_floats(s) + t.weight_numel();
}

void conv3x3_backward(const Conv3x3Shape& s, const float* x, const float* weight, const float* dy,
                      float* dx, float* dweight, float* dbias, float* scratch, simd::Level level) {
  check(s);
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
}

}  // namespace dvs::engine::ops
