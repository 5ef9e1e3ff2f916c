#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "dvs/core/training/sequence.hpp"

// Path-level quality of a trained model on (held-out) sequences, next to the unstabilized camera
// and the causal exponential EIS baseline, in the library's path metrics
// (smoothing/path_quality.hpp, as bench/real_motion scores): the high-frequency jitter of the
// virtual path, the FOV its crop keeps and how far it strays from the real camera, and, where a
// true intended path is known (dvs_synth's intended_per_frame.csv), the residual frame-to-frame
// rotation against it.
namespace dvs::core::training {

struct EvalInput {
  const TrainSequence* sequence = nullptr;
  std::string truth_csv;  // empty: no truth
};

// One input per sequence; the first paper_folders.size() sequences are those folders, and each
// one's truth is its intended_per_frame.csv when it has one.
std::vector<EvalInput> evaluation_inputs(const std::vector<TrainSequence>& data,
                                         const std::vector<std::string>& paper_folders);

// Writes a markdown table to `out`. Without `soft_threshold`, the weight file's own applies.
void evaluate_model(const std::string& weights, const std::vector<EvalInput>& inputs,
                    std::optional<double> soft_threshold, std::ostream& out);

}  // namespace dvs::core::training
