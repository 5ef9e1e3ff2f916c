#pragma once

#include <cstdint>

#include "dvs/engine/tensor.hpp"

namespace dvs::engine::nn {

// A small, fully specified random source (splitmix64), so initialisation is bit-identical on
// every platform and standard library for the same seed.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next_u64();
  // Uniform in [lo, hi) with 24 random bits.
  float uniform(float lo, float hi);

 private:
  std::uint64_t state_;
};

// Xavier/Glorot uniform: U(+-sqrt(6 / (fan_in + fan_out))).
void xavier_uniform(Tensor& t, int fan_in, int fan_out, Rng& rng);
// U(+-bound) for every element (the LSTM uses bound = 1/sqrt(hidden)).
void uniform(Tensor& t, float bound, Rng& rng);

}  // namespace dvs::engine::nn
