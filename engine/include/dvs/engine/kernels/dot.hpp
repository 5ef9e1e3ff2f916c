#pragma once

#include <cstddef>

#include "dvs/engine/simd/level.hpp"

namespace dvs::kernels {

// Inner product of two float arrays. The reference is the plain sequential loop that the SIMD
// versions are tested against; they reorder the sum, so they agree to rounding only.
float dot_reference(const float* a, const float* b, std::size_t n);
float dot(const float* a, const float* b, std::size_t n, simd::Level level);
inline float dot(const float* a, const float* b, std::size_t n) {
  return dot(a, b, n, simd::best_level());
}

namespace detail {
// One explicit specialization per compiled level, each in its own translation unit.
template <simd::Level L>
float dot_simd(const float* a, const float* b, std::size_t n);
}  // namespace detail

}  // namespace dvs::kernels
