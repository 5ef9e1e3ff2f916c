#pragma once

#include <cstdint>

#include "dvs/core/training/sequence.hpp"

// A small synthetic training sequence with exact flows: a hand-shake-like gyro (sums of sines
// plus a slow pan, seeded), frames at a fixed rate, and for every frame pair the flow that a
// pure rotation of a distant scene produces (no rolling shutter), at the requested flow size.
// For tests and smoke runs; real training data comes from recordings or dvs_synth.
namespace dvs::core::training {

struct SyntheticOptions {
  double seconds = 4.0;
  double fps = 30.0;
  double gyro_hz = 200.0;
  double shake_deg = 1.5;      // amplitude of the shake
  double pan_deg_s = 5.0;      // slow pan about the vertical axis
  int flow_w = 0, flow_h = 0;  // 0: no flows
  Intrinsics camera{500.0, 500.0, 320.0, 240.0, 640, 480};
  std::uint64_t seed = 1;
};

TrainSequence synthetic_sequence(const SyntheticOptions& options);

}  // namespace dvs::core::training
