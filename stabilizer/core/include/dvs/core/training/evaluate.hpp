#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "dvs/core/training/sequence.hpp"

// Path-level quality of a trained model on (held-out) sequences, next to the unstabilized camera
// and the causal exponential EIS baseline: how smooth the virtual path is, how far it strays
// from the real camera (what the crop must absorb) and, where a true intended path is known
// (dvs_synth's intended_per_frame.csv), the residual frame-to-frame rotation against it.
namespace dvs::core::training {

struct EvalInput {
  const TrainSequence* sequence = nullptr;
  std::string truth_csv;  // empty: no truth
};

// Writes a markdown table to `out`. Without `soft_threshold`, the weight file's own applies.
void evaluate_model(const std::string& weights, const std::vector<EvalInput>& inputs,
                    std::optional<double> soft_threshold, std::ostream& out);

}  // namespace dvs::core::training
