// Compiled once per instruction set by dvs_add_simd_kernels.
#include "fma_peak.hpp"
#include "dvs/engine/simd/arch.hpp"

namespace dvs::bench {

using namespace dvs::simd::this_arch;

template <>
float FmaPeak<kLevel>::run(std::int64_t iterations) {
  FloatBatch a[12];
  for (int i = 0; i < 12; ++i) {
    a[i] = FloatBatch(1.0f + 0.001f * static_cast<float>(i));
  }
  const FloatBatch m(0.999999f), c(1e-7f);
  for (std::int64_t it = 0; it < iterations; ++it) {
    for (int i = 0; i < 12; ++i) {
      a[i] = xsimd::fma(a[i], m, c);
    }
  }
  FloatBatch s = a[0];
  for (int i = 1; i < 12; ++i) {
    s += a[i];
  }
  return xsimd::hadd(s);
}

template <>
int FmaPeak<kLevel>::lanes() {
  return static_cast<int>(kFloatLanes);
}

}  // namespace dvs::bench
