#include "dvs/engine/kernels/dot.hpp"

namespace dvs::kernels {

float dot_reference(const float* a, const float* b, std::size_t n) {
  float sum = 0.0f;
  for (std::size_t i = 0; i < n; ++i) {
    sum += a[i] * b[i];
  }
  return sum;
}

float dot(const float* a, const float* b, std::size_t n, simd::Level level) {
  switch (level) {
#if defined(__x86_64__)
    case simd::Level::kSse2:
      return detail::dot_simd<simd::Level::kSse2>(a, b, n);
    case simd::Level::kAvx2Fma:
      return detail::dot_simd<simd::Level::kAvx2Fma>(a, b, n);
    case simd::Level::kAvx512:
      return detail::dot_simd<simd::Level::kAvx512>(a, b, n);
#elif defined(__aarch64__)
    case simd::Level::kNeon64:
      return detail::dot_simd<simd::Level::kNeon64>(a, b, n);
#endif
    default:
      return dot_reference(a, b, n);
  }
}

}  // namespace dvs::kernels
