#include "dvs/engine/ops/pool.hpp"

#include <cstddef>

namespace dvs::engine::ops {

void maxpool_forward_reference(const MaxPoolShape& s, const float* x, float* y,
                               std::uint8_t* argmax) {
  const int oh = s.out_h(), ow = s.out_w();
  for (int p = 0; p < s.planes; ++p) {
    const float* xp = x + std::size_t(p) * s.h * s.w;
    for (int oy = 0; oy < oh; ++oy) {
      for (int ox = 0; ox < ow; ++ox) {
        float best = xp[std::size_t(oy * s.k) * s.w + ox * s.k];
        int best_i = 0;
        for (int ky = 0; ky < s.k; ++ky) {
          for (int kx = 0; kx < s.k; ++kx) {
            const float v = xp[std::size_t(oy * s.k + ky) * s.w + ox * s.k + kx];
            if (v > best) {
              best = v;
              best_i = ky * s.k + kx;
            }
          }
        }
        const std::size_t o = (std::size_t(p) * oh + oy) * ow + ox;
        y[o] = best;
        if (argmax) {
          argmax[o] = static_cast<std::uint8_t>(best_i);
        }
      }
    }
  }
}

void maxpool_backward_reference(const MaxPoolShape& s, const float* dy, const std::uint8_t* argmax,
                                float* dx) {
  const int oh = s.out_h(), ow = s.out_w();
  for (int p = 0; p < s.planes; ++p) {
    for (int oy = 0; oy < oh; ++oy) {
      for (int ox = 0; ox < ow; ++ox) {
        const std::size_t o = (std::size_t(p) * oh + oy) * ow + ox;
        const int ky = argmax[o] / s.k, kx = argmax[o] % s.k;
        dx[(std::size_t(p) * s.h + oy * s.k + ky) * s.w + ox * s.k + kx] += dy[o];
      }
    }
  }
}

}  // namespace dvs::engine::ops
