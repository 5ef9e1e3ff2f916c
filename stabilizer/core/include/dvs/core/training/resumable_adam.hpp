#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "dvs/engine/io/weights_file.hpp"
#include "dvs/engine/optim/optimizers.hpp"

// Adam with its state exposed, so that a checkpoint can hold the moments: a resumed run then
// continues exactly. A fresh Adam after resuming is not harmless: its first step moves every
// weight by about lr in the sign of its gradient (measured here: a stage-1 loss of 0.033 became
// 9.6 at the first update after such a restart). The update rule is the engine's Adam
// (PyTorch's), operation for operation, so both give the same bits (tested).
namespace dvs::core::training {

class ResumableAdam {
 public:
  ResumableAdam(std::vector<engine::Parameter*> params, const engine::optim::AdamOptions& options);
  void step();
  void set_lr(float lr) { options_.lr = lr; }
  std::int64_t steps() const { return t_; }

  // The moments as tensors "adam.m.<param>" / "adam.v.<param>" and the step count in the header.
  engine::io::WeightFile state() const;
  // Refuses (WeightFileError naming `source`) a state whose parameters or shapes differ.
  void load_state(const engine::io::WeightFile& file, std::string_view source);

 private:
  std::vector<engine::Parameter*> params_;
  engine::optim::AdamOptions options_;
  std::vector<std::vector<float>> m_, v_;
  std::int64_t t_ = 0;
};

}  // namespace dvs::core::training
