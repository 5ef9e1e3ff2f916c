#pragma once

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "dvs/engine/simd/level.hpp"

namespace dvs::engine::testing {

// Deterministic test data: splitmix64 mapped to [lo, hi).
class TestRng {
 public:
  explicit TestRng(std::uint64_t seed) : s_(seed) {}
  float uniform(float lo, float hi) {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return lo + (hi - lo) * static_cast<float>(z >> 40) * 0x1p-24f;
  }
  std::vector<float> vec(std::size_t n, float lo = -1.0f, float hi = 1.0f) {
    std::vector<float> v(n);
    for (auto& x : v) {
      x = uniform(lo, hi);
    }
    return v;
  }

 private:
  std::uint64_t s_;
};

// The SIMD levels this CPU can run.
inline std::vector<simd::Level> runnable_levels() {
  std::vector<simd::Level> out;
  for (simd::Level l : simd::compiled_levels()) {
    if (simd::cpu_supports(l)) {
      out.push_back(l);
    }
  }
  return out;
}

// Heavy shapes are skipped in emulated (qemu) and sanitizer runs, which set this variable.
inline bool light_mode() {
  const char* v = std::getenv("DVS_ENGINE_TESTS_LIGHT");
  return v != nullptr && v[0] == '1';
}

// Bound on the difference of two float sums of `terms` products whose absolute values add up to
// `abs_sum`: each summation order is within terms * eps * abs_sum of the exact value.
inline double accumulation_bound(double terms, double abs_sum) {
  return 2.0 * (terms + 2.0) * 0x1p-24 * abs_sum + 1e-6;
}

}  // namespace dvs::engine::testing
