#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>

#include "dvs/engine/simd/level.hpp"

namespace dvs::simd {
namespace {

TEST(SimdLevel, BestLevelIsCompiledAndSupported) {
  const Level best = best_level();
  const auto compiled = compiled_levels();
  EXPECT_NE(std::find(compiled.begin(), compiled.end(), best), compiled.end());
  EXPECT_TRUE(cpu_supports(best));
  // The baseline of the architecture is always usable.
  EXPECT_TRUE(cpu_supports(compiled.front()));
}

TEST(SimdLevel, NamesRoundTrip) {
  for (Level level : {Level::kSse2, Level::kAvx2Fma, Level::kAvx512, Level::kNeon64}) {
    const auto parsed = parse_level(level_name(level));
    ASSERT_TRUE(parsed.has_value());
    EXPECT_EQ(*parsed, level);
  }
  EXPECT_FALSE(parse_level("mmx").has_value());
}

// The SSE2-only run (ctest runs this binary under an emulated CPU without AVX) states which
// level it must find, so a dispatcher that ignores the CPU fails here instead of passing by luck.
TEST(SimdLevel, MatchesExpectationFromEnvironment) {
  const char* expected = std::getenv("DVS_EXPECT_BEST_SIMD");
  if (expected == nullptr) {
    GTEST_SKIP() << "DVS_EXPECT_BEST_SIMD not set";
  }
  EXPECT_EQ(std::string(level_name(best_level())), expected);
}

}  // namespace
}  // namespace dvs::simd
