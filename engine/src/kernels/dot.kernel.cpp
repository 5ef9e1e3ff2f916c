// Compiled once per instruction set by dvs_add_simd_kernels.
#include "dvs/engine/kernels/dot.hpp"
#include "dvs/engine/simd/arch.hpp"

namespace dvs::kernels::detail {

using namespace dvs::simd::this_arch;

template <>
float dot_simd<kLevel>(const float* a, const float* b, std::size_t n) {
  // Four accumulators hide the FMA latency; the tail is done in scalar code.
  constexpr std::size_t kStep = 4 * kFloatLanes;
  FloatBatch acc0(0.0f), acc1(0.0f), acc2(0.0f), acc3(0.0f);
  std::size_t i = 0;
  for (; i + kStep <= n; i += kStep) {
    acc0 = xsimd::fma(FloatBatch::load_unaligned(a + i), FloatBatch::load_unaligned(b + i), acc0);
    acc1 = xsimd::fma(FloatBatch::load_unaligned(a + i + kFloatLanes),
                      FloatBatch::load_unaligned(b + i + kFloatLanes), acc1);
    acc2 = xsimd::fma(FloatBatch::load_unaligned(a + i + 2 * kFloatLanes),
                      FloatBatch::load_unaligned(b + i + 2 * kFloatLanes), acc2);
    acc3 = xsimd::fma(FloatBatch::load_unaligned(a + i + 3 * kFloatLanes),
                      FloatBatch::load_unaligned(b + i + 3 * kFloatLanes), acc3);
  }
  for (; i + kFloatLanes <= n; i += kFloatLanes) {
    acc0 = xsimd::fma(FloatBatch::load_unaligned(a + i), FloatBatch::load_unaligned(b + i), acc0);
  }
  float sum = xsimd::hadd((acc0 + acc1) + (acc2 + acc3));
  for (; i < n; ++i) {
    sum += a[i] * b[i];
  }
  return sum;
}

}  // namespace dvs::kernels::detail
