#include "dvs/engine/nn/init.hpp"

#include <cmath>

namespace dvs::engine::nn {

std::uint64_t Rng::next_u64() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

float Rng::uniform(float lo, float hi) {
  const float u = static_cast<float>(next_u64() >> 40) * 0x1p-24f;
  return lo + (hi - lo) * u;
}

void xavier_uniform(Tensor& t, int fan_in, int fan_out, Rng& rng) {
  uniform(t, std::sqrt(6.0f / static_cast<float>(fan_in + fan_out)), rng);
}

void uniform(Tensor& t, float bound, Rng& rng) {
  for (std::int64_t i = 0; i < t.numel(); ++i) {
    t[i] = rng.uniform(-bound, bound);
  }
}

}  // namespace dvs::engine::nn
