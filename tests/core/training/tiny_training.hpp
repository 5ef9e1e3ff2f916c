#pragma once

// The tiny network, data and options the trainer tests share: small enough for a few updates in
// a unit test, with a 16x16 flow input when asked.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dvs/core/training/synthetic.hpp"
#include "dvs/core/training/trainer.hpp"

namespace dvs::core::training::tiny {

inline engine::nn::NetworkConfig config() {
  engine::nn::NetworkConfig c = model::network_config_for_flow(16, 16);
  c.lstm_hidden = {24, 24};
  c.fc_hidden = 24;
  c.code = 8;
  return c;
}

// Two 3 s synthetic sequences (seeds 1 and 2), with 16x16 flows when `flow`.
inline std::vector<TrainSequence> data(bool flow) {
  std::vector<TrainSequence> out;
  for (std::uint64_t s = 1; s <= 2; ++s) {
    SyntheticOptions o;
    o.seconds = 3.0;
    o.seed = s;
    o.shake_deg = 2.0;
    if (flow) {
      o.flow_w = 16;
      o.flow_h = 16;
    }
    out.push_back(synthetic_sequence(o));
  }
  return out;
}

inline TrainerOptions options(bool use_flow, int threads) {
  TrainerOptions o;
  o.model.use_flow = use_flow;
  o.clip_length = 10;
  o.threads = threads;
  o.adam.lr = 2e-3f;
  o.seed = 7;
  return o;
}

// `n` clips picked from `starts` by a fixed stride, a different set for each `at`.
inline std::vector<ClipRef> batch_of(const std::vector<ClipRef>& starts, std::size_t n,
                                     std::size_t at) {
  std::vector<ClipRef> b;
  for (std::size_t i = 0; i < n; ++i) {
    b.push_back(starts[(at * 7 + i * 13) % starts.size()]);
  }
  return b;
}

}  // namespace dvs::core::training::tiny
