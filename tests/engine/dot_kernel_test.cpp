#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "dvs/engine/kernels/dot.hpp"

namespace dvs::kernels {
namespace {

double dot_double(const std::vector<float>& a, const std::vector<float>& b, double* abs_sum) {
  double sum = 0.0;
  *abs_sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sum += static_cast<double>(a[i]) * b[i];
    *abs_sum += std::abs(static_cast<double>(a[i]) * b[i]);
  }
  return sum;
}

// Sizes cover empty input, every SIMD remainder for 4-, 8- and 16-lane registers, and the
// unrolled main loop.
const std::vector<std::size_t> kSizes = {0,  1,  2,  3,  4,  5,  7,   8,   9,   15,  16,   17,
                                         31, 32, 33, 63, 64, 65, 127, 128, 129, 511, 1000, 4099};

TEST(DotKernel, EveryLevelAgreesWithReferenceWithinAccumulationBound) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
  for (simd::Level level : simd::compiled_levels()) {
    if (!simd::cpu_supports(level)) {
      continue;
    }
    for (std::size_t n : kSizes) {
      std::vector<float> a(n), b(n);
      for (std::size_t i = 0; i < n; ++i) {
        a[i] = dist(rng);
        b[i] = dist(rng);
      }
      double abs_sum = 0.0;
      const double exact = dot_double(a, b, &abs_sum);
      // Any summation order of n float products is within n * eps * sum|a_i b_i| of the exact
      // value (plus one rounding for each product).
      const double bound = (static_cast<double>(n) + 1.0) * 0x1p-24 * abs_sum + 1e-30;
      EXPECT_NEAR(dot(a.data(), b.data(), n, level), exact, bound)
          << "level " << simd::level_name(level) << ", n = " << n;
      EXPECT_NEAR(dot_reference(a.data(), b.data(), n), exact, bound) << "n = " << n;
    }
  }
}

TEST(DotKernel, DispatchedCallUsesABestLevelResult) {
  std::vector<float> a(100, 0.5f), b(100, 2.0f);
  EXPECT_FLOAT_EQ(dot(a.data(), b.data(), a.size()), 100.0f);
}

}  // namespace
}  // namespace dvs::kernels
