#pragma once

// One output pixel of the plane warp with the border rule, for the reference and for the lanes
// a kernel cannot take on its fast path. Internal linkage (static): each kernel source gets its
// own copy compiled for its instruction set, so none is shared with another level's code.

#include <cmath>
#include <cstdint>
#include <cstring>

#include "warp_kernels.hpp"

namespace dvs::video::warp_kernels {

// Fixed-point coordinate of s, or false when s is so far outside a plane of `extent` samples
// that every tap reads the border (this also catches NaN and infinities before any conversion).
static inline bool fixed_coordinate(float s, int extent, std::int32_t& fixed) {
  if (!(s >= -2.0f && s <= static_cast<float>(extent) + 1.0f)) {
    return false;
  }
  fixed = static_cast<std::int32_t>(std::nearbyint(s * static_cast<float>(1 << kFracBits)));
  return true;
}

template <class Sample>
static inline int tap(const SourcePlane& p, int x, int y) {
  if (x < 0 || y < 0 || x >= p.width || y >= p.height) {
    return p.border;
  }
  Sample v;
  std::memcpy(&v, p.data + y * p.stride + static_cast<std::ptrdiff_t>(x) * sizeof(Sample),
              sizeof(Sample));
  return v;
}

// The bilinear blend of four taps at fractions fx, fy (in 1/2^kFracBits).
static inline std::int32_t blend(std::int32_t p00, std::int32_t p01, std::int32_t p10,
                                 std::int32_t p11, std::int32_t fx, std::int32_t fy) {
  constexpr int F = kFracBits;
  const std::int32_t top = p00 * (1 << F) + (p01 - p00) * fx;
  const std::int32_t bottom = p10 * (1 << F) + (p11 - p10) * fx;
  return (top * (1 << F) + (bottom - top) * fy + (1 << (2 * F - 1))) >> (2 * F);
}

template <class Sample>
static inline Sample sample_pixel(const SourcePlane& p, float sx, float sy) {
  std::int32_t xf = 0, yf = 0;
  if (!fixed_coordinate(sx, p.width, xf) || !fixed_coordinate(sy, p.height, yf)) {
    return static_cast<Sample>(p.border);
  }
  constexpr std::int32_t mask = (1 << kFracBits) - 1;
  const int ix = xf >> kFracBits, iy = yf >> kFracBits;  // C++20: arithmetic shift = floor
  return static_cast<Sample>(blend(tap<Sample>(p, ix, iy), tap<Sample>(p, ix + 1, iy),
                                   tap<Sample>(p, ix, iy + 1), tap<Sample>(p, ix + 1, iy + 1),
                                   xf & mask, yf & mask));
}

static inline void row_coords_scalar(const RowGeometry& g, int cell, int x0, int x1, float* sx,
                                     float* sy) {
  const float vx = g.vx[cell], dx = g.vx[cell + 1] - g.vx[cell];
  const float vy = g.vy[cell], dy = g.vy[cell + 1] - g.vy[cell];
  for (int x = x0; x < x1; ++x) {
    const float a = g.col_weight[x];
    sx[x] = vx + a * dx;
    sy[x] = vy + a * dy;
  }
}

}  // namespace dvs::video::warp_kernels
