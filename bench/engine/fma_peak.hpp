#pragma once

#include <cstdint>

#include "dvs/engine/simd/level.hpp"

namespace dvs::bench {

// 12 independent FMA chains of full-width vectors, `iterations` times: the single-core peak
// that the layer benchmarks are compared with. Returns a value to keep the work alive.
template <simd::Level L>
struct FmaPeak {
  static float run(std::int64_t iterations);
  static int lanes();
};

}  // namespace dvs::bench
