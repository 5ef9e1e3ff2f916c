// The plane warp's plain reference: one pixel at a time (built with -ffp-contract=off, like the
// kernels, so that its coordinates round the same way on every architecture).
#include "warp_kernels.hpp"
#include "warp_pixel.hpp"

namespace dvs::video::warp_kernels {

void row_coords_reference(const RowGeometry& g, float* sx, float* sy) {
  for (int c = 0; c < g.cells; ++c) {
    row_coords_scalar(g, c, g.cell_begin[c], g.cell_begin[c + 1], sx, sy);
  }
}

void sample_u8_reference(const SourcePlane& p, const float* sx, const float* sy, int n,
                         std::uint8_t* out) {
  for (int k = 0; k < n; ++k) {
    out[k] = sample_pixel<std::uint8_t>(p, sx[k], sy[k]);
  }
}

void sample_u16_reference(const SourcePlane& p, const float* sx, const float* sy, int n,
                          std::uint16_t* out) {
  for (int k = 0; k < n; ++k) {
    out[k] = sample_pixel<std::uint16_t>(p, sx[k], sy[k]);
  }
}

}  // namespace dvs::video::warp_kernels
