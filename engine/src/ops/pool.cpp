#include <stdexcept>
#include <string>

#include "dvs/engine/ops/pool.hpp"
#include "dvs/engine/simd/dispatch.hpp"
#include "fault.hpp"
#include "kernels.hpp"

namespace dvs::engine::ops {

void maxpool_forward(const MaxPoolShape& s, const float* x, float* y, std::uint8_t* argmax,
                     simd::Level level) {
  if (s.k < 1 || s.k > 16) {
    throw std::invalid_argument("maxpool: window " + std::to_string(s.k) + " not in [1, 16]");
  }
  simd::with_level(level, [&](auto l) {
    kernels::Pool<l.value>::forward(s.planes, s.h, s.w, s.k, x, y, argmax);
  });
}

void maxpool_backward(const MaxPoolShape& s, const float* dy, const std::uint8_t* argmax, float* dx,
                      simd::Level level) {
  if (s.k < 1 || s.k > 16) {
    throw std::invalid_argument("maxpool: window " + std::to_string(s.k) + " not in [1, 16]");
  }
  simd::with_level(level, [&](auto l) {
    kernels::Pool<l.value>::backward(s.planes, s.h, s.w, s.k, dy, argmax, dx);
  });
  fault::negate_if("maxpool_backward", dx, std::size_t(s.planes) * s.h * s.w);
}

}  // namespace dvs::engine::ops
