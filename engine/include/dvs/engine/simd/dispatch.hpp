#pragma once

// For ordinary (non-kernel) sources: calls `f(std::integral_constant<Level, L>{})` for the
// run-time `level`, so a kernel family `K<L>::fn` is reached through one switch per call site.

#include <type_traits>

#include "dvs/engine/simd/level.hpp"

namespace dvs::simd {

template <class F>
decltype(auto) with_level(Level level, F&& f) {
  switch (level) {
#if defined(__x86_64__)
    case Level::kAvx512:
      return f(std::integral_constant<Level, Level::kAvx512>{});
    case Level::kAvx2Fma:
      return f(std::integral_constant<Level, Level::kAvx2Fma>{});
    default:
      return f(std::integral_constant<Level, Level::kSse2>{});
#elif defined(__aarch64__)
    default:
      return f(std::integral_constant<Level, Level::kNeon64>{});
#endif
  }
}

}  // namespace dvs::simd
