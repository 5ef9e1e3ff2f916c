#include <vector>

#include "dvs/engine/ops/conv.hpp"
#include "dvs/engine/ops/pool.hpp"

namespace dvs::engine::ops {

void conv3x3_forward_reference(const Conv3x3Shape& s, const float* x, const float* weight,
                               const float* bias, float* y) {
  const std::size_t plane = std::size_t(s.h) * s.w;
  for (int n = 0; n < s.n; ++n) {
    for (int co = 0; co < s.cout; ++co) {
      float* yp = y + (std::size_t(n) * s.cout + co) * plane;
      for (int yy = 0; yy < s.h; ++yy) {
        for (int xx = 0; xx < s.w; ++xx) {
          float sum = bias ? bias[co] : 0.0f;
          for (int ci = 0; ci < s.cin; ++ci) {
            const float* xp = x + (std::size_t(n) * s.cin + ci) * plane;
            const float* wp = weight + (std::size_t(co) * s.cin + ci) * 9;
            for (int ky = 0; ky < 3; ++ky) {
              const int iy = yy + ky - 1;
              if (iy < 0 || iy >= s.h) {
                continue;
              }
              for (int kx = 0; kx < 3; ++kx) {
                const int ix = xx + kx - 1;
                if (ix < 0 || ix >= s.w) {
                  continue;
                }
                sum += wp[ky * 3 + kx] * xp[std::size_t(iy) * s.w + ix];
              }
            }
          }
          yp[std::size_t(yy) * s.w + xx] = sum;
        }
      }
    }
  }
}

void conv3x3_backward_reference(const Conv3x3Shape& s, const float* x, const float* weight,
                                const float* dy, float* dx, float* dweight, float* dbias) {
  const std::size_t plane = std::size_t(s.h) * s.w;
  for (int n = 0; n < s.n; ++n) {
    for (int co = 0; co < s.cout; ++co) {
      const float* dyp = dy + (std::size_t(n) * s.cout + co) * plane;
      for (int yy = 0; yy < s.h; ++yy) {
        for (int xx = 0; xx < s.w; ++xx) {
          const float g = dyp[std::size_t(yy) * s.w + xx];
          if (dbias) {
            dbias[co] += g;
          }
          for (int ci = 0; ci < s.cin; ++ci) {
            const std::size_t xoff = (std::size_t(n) * s.cin + ci) * plane;
            const std::size_t woff = (std::size_t(co) * s.cin + ci) * 9;
            for (int ky = 0; ky < 3; ++ky) {
              const int iy = yy + ky - 1;
              if (iy < 0 || iy >= s.h) {
                continue;
              }
              for (int kx = 0; kx < 3; ++kx) {
                const int ix = xx + kx - 1;
                if (ix < 0 || ix >= s.w) {
                  continue;
                }
                const std::size_t xi = xoff + std::size_t(iy) * s.w + ix;
                if (dweight) {
                  dweight[woff + ky * 3 + kx] += g * x[xi];
                }
                if (dx) {
                  dx[xi] += g * weight[woff + ky * 3 + kx];
                }
              }
            }
          }
        }
      }
    }
  }
}

void conv3x3_relu_maxpool_backward_reference(const Conv3x3Shape& s, int k, const float* x,
                                             const float* weight, const float* y, const float* dy,
                                             const std::uint8_t* argmax, float* dx, float* dweight,
                                             float* dbias) {
  const MaxPoolShape ps{s.n * s.cout, s.h, s.w, k};
  const std::size_t pooled = std::size_t(ps.planes) * ps.out_h() * ps.out_w();
  // y = max-pool(ReLU(conv)): the gradient passes where y > 0 (then the winner is positive).
  std::vector<float> gp(pooled);
  for (std::size_t i = 0; i < pooled; ++i) {
    gp[i] = y[i] > 0.0f ? dy[i] : 0.0f;
  }
  std::vector<float> dconv(s.out_numel(), 0.0f);
  maxpool_backward_reference(ps, gp.data(), argmax, dconv.data());
  conv3x3_backward_reference(s, x, weight, dconv.data(), dx, dweight, dbias);
}

}  // namespace dvs::engine::ops
