#pragma once

// The plane warp's kernel family, compiled once per instruction set (warp.kernel.cpp) beside its
// plain reference (warp_reference.cpp). Only raw pointers and plain aggregates cross this
// boundary, as for the engine's kernels (see dvs/engine/simd/arch.hpp).
//
// The arithmetic is integer after one float step, so every level gives the reference's bits:
//   source coordinate   s = v[j] + a * (v[j + 1] - v[j])   (float, one multiply then one add;
//                       these sources are built with -ffp-contract=off so no level fuses them)
//   fixed point         S = nearest-even(s * 2^kFracBits), i = S >> kFracBits, f = S & mask
//   bilinear            top = p00 * 2^F + (p01 - p00) * fx, bottom likewise on row i + 1,
//                       out = (top * 2^F + (bottom - top) * fy + 2^(2F-1)) >> 2F
// Taps outside the plane read the border value (cv::BORDER_CONSTANT's rule). With F = 7 every
// intermediate of a 16-bit sample fits in int32: |top| < 2^23, the sum < 2^31.

#include <cstddef>
#include <cstdint>

#include "dvs/engine/simd/level.hpp"

namespace dvs::video::warp_kernels {

inline constexpr int kFracBits = 7;

// One plane of 8- or 16-bit samples; `stride` in bytes.
struct SourcePlane {
  const std::uint8_t* data;
  std::ptrdiff_t stride;
  int width;
  int height;
  int border;  // the value of every tap outside the plane
};

// One output row's mesh geometry: the mesh row interpolated at this output row (vx, vy: `cells`
// + 1 vertices), the first output column of each cell (cell_begin[cells] = the row's width) and
// each output column's weight of its cell's right vertex.
struct RowGeometry {
  const float* vx;
  const float* vy;
  const int* cell_begin;
  int cells;
  const float* col_weight;
};

template <simd::Level L>
struct Warp {
  // sx[x], sy[x] for x in [0, cell_begin[cells]).
  static void row_coords(const RowGeometry& g, float* sx, float* sy);
  // out[k] = the plane sampled at (sx[k], sy[k]) for k in [0, n).
  static void sample_u8(const SourcePlane& p, const float* sx, const float* sy, int n,
                        std::uint8_t* out);
  static void sample_u16(const SourcePlane& p, const float* sx, const float* sy, int n,
                         std::uint16_t* out);
};

void row_coords_reference(const RowGeometry& g, float* sx, float* sy);
void sample_u8_reference(const SourcePlane& p, const float* sx, const float* sy, int n,
                         std::uint8_t* out);
void sample_u16_reference(const SourcePlane& p, const float* sx, const float* sy, int n,
                          std::uint16_t* out);

}  // namespace dvs::video::warp_kernels
