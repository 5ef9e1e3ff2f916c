#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "dvs/engine/io/weights_file.hpp"
#include "dvs/engine/optim/optimizers.hpp"

// The engine's Adam with its state kept in a checkpoint file, so that a resumed run continues
// exactly. A fresh Adam after resuming is not harmless: its first step moves every weight by
// about lr in the sign of its gradient (measured here: a stage-1 loss of 0.033 became 9.6 at the
// first update after such a restart). The update itself is engine::optim::Adam's (the only copy).
namespace dvs::core::training {

class ResumableAdam {
 public:
  ResumableAdam(std::vector<engine::Parameter*> params, const engine::optim::AdamOptions& options);
  void step() { adam_.step(); }
  void set_lr(float lr) { adam_.set_lr(lr); }
  std::int64_t steps() const { return adam_.steps(); }
  const engine::optim::Adam& adam() const { return adam_; }

  // The moments as tensors "adam.m.<param>" / "adam.v.<param>" and the step count in the header.
  engine::io::WeightFile state() const;
  // Refuses (WeightFileError naming `source`) a state whose parameters or shapes differ.
  void load_state(const engine::io::WeightFile& file, std::string_view source);

 private:
  engine::optim::Adam adam_;
};

}  // namespace dvs::core::training
