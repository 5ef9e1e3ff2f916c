#pragma once

#include <cstdint>
#include <vector>

#include "dvs/engine/autodiff/tape.hpp"

namespace dvs::engine::optim {

struct AdamOptions {
  float lr = 1e-4f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-8f;
  float weight_decay = 0.0f;
  // false: classic Adam with L2 added to the gradient (g += wd * w), as the reference (PyTorch
  // Adam); true: AdamW, the decay applied to the weights directly (w -= lr * wd * w).
  bool decoupled = false;
};

// What Adam carries between steps: the step count and, per parameter (in the optimizer's order),
// the first and second moments, one float per weight. Enough to continue a run bit-exactly.
struct AdamState {
  std::int64_t steps = 0;
  std::vector<std::vector<float>> first_moment, second_moment;
};

// Adam / AdamW with bias correction, PyTorch's update rule. Each step() bumps the parameters'
// versions.
class Adam {
 public:
  Adam(std::vector<Parameter*> params, const AdamOptions& options);
  void step();
  void set_lr(float lr) { options_.lr = lr; }
  const AdamOptions& options() const { return options_; }
  std::int64_t steps() const { return t_; }
  const std::vector<Parameter*>& parameters() const { return params_; }

  // A copy of the state (for checkpoints).
  AdamState state() const;
  // Replaces the whole state. Throws std::invalid_argument, saying which parameter (name and
  // index) and the sizes expected and given, when the parameter count or a moment's size differs
  // or the step count is negative; a refused state leaves the optimizer unchanged.
  void restore(const AdamState& state);

 private:
  std::vector<Parameter*> params_;
  AdamOptions options_;
  std::vector<Tensor> m_, v_;
  std::int64_t t_ = 0;
};

struct SgdOptions {
  float lr = 1e-2f;
  float momentum = 0.9f;
  float weight_decay = 0.0f;  // L2 added to the gradient
};

// SGD with (PyTorch-style) momentum: b = mu * b + g (b = g at the first step), w -= lr * b.
class Sgd {
 public:
  Sgd(std::vector<Parameter*> params, const SgdOptions& options);
  void step();
  void set_lr(float lr) { options_.lr = lr; }

 private:
  std::vector<Parameter*> params_;
  SgdOptions options_;
  std::vector<Tensor> buf_;
  bool first_ = true;
};

// Scales all gradients so that their global L2 norm is at most max_norm; returns the norm
// before clipping (computed in double).
double clip_grad_norm(const std::vector<Parameter*>& params, double max_norm);

}  // namespace dvs::engine::optim
