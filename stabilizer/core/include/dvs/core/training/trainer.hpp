#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "dvs/core/losses/losses.hpp"
#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/training/resumable_adam.hpp"
#include "dvs/core/training/sequence.hpp"
#include "dvs/engine/nn/network.hpp"
#include "dvs/engine/optim/optimizers.hpp"

// One update of unsupervised training (docs/architecture.md §5): a batch of clips rolled out step
// by step through the model (features, network, output step, virtual-pose feedback — the same code
// as inference), each step's loss gradient seeded on that step's output, one backward pass through
// time over the whole clip (the LSTM state carries gradients, the virtual-pose feedback does
// not), gradients summed over the workers in a fixed order, then one Adam step.
namespace dvs::core::training {

struct TrainerOptions {
  model::ModelOptions model;
  int clip_length = 50;
  int threads = 2;  // the batch is split in this many contiguous parts, one tape each
  engine::optim::AdamOptions adam{1e-4f, 0.9f, 0.999f, 1e-8f, 1e-4f, false};
  double clip_grad_norm = 0.0;  // 0: no clipping
  // Augmentation: the initial virtual poses are the real ones rotated by a random rotation of
  // up to this angle (uniform axis, uniform angle).
  double perturb_deg = 6.0;
  // Gyro corruption: the share of clips (drawn per clip and update from the seed) of sequences
  // with a `measured` track that are rolled out on it. No sequence has one by default.
  double measured_probability = 1.0;
  // Centring loss (losses::centring_loss) added in stages 2 and 3; 0 = the reference's stages.
  double centring_weight = 0.0;
  double centring_sigma_steps = 2.5;
  // Stage 3's optical-flow weight (the reference's 0.1). The loss is a squared distance in
  // frame-size units, so 1 px of misfit on a 320-px frame is about 1e-5 before weighting.
  double flow_weight = 0.1;
  // The smoothness weights of every stage (the reference's 10 and 200). The stability metrics
  // score the output path's spectrum, and these are the terms that shape it.
  double c1_weight = losses::LossWeights::stage(1).c1;
  double c2_weight = losses::LossWeights::stage(1).c2;
  losses::ProtrusionOptions protrusion;
  std::uint64_t seed = 1;
};

struct UpdateStats {
  std::array<double, losses::kLossTerms> terms{};  // unweighted, mean per step
  double total = 0.0;                              // weighted, mean per step (the objective)
  double grad_norm = 0.0;                          // before clipping
  int steps = 0;                                   // clip steps evaluated (batch × length)
};

class Trainer {
 public:
  // `data` must outlive the trainer. The network starts from init(seed) unless loaded.
  Trainer(const engine::nn::NetworkConfig& config, const TrainerOptions& options,
          const std::vector<TrainSequence>* data);
  ~Trainer();

  engine::nn::Network& network() { return *net_; }
  const TrainerOptions& options() const { return options_; }
  void set_lr(float lr) { adam_->set_lr(lr); }
  // The optimizer's moments, for checkpoints (see resumable_adam.hpp).
  ResumableAdam& optimizer() { return *adam_; }

  // Trains on `batch` with the losses of `stage` (1..3). `update_index` seeds the augmentation,
  // so a run is reproducible from the seed and resumable from any update.
  UpdateStats update(std::span<const ClipRef> batch, int stage, std::uint64_t update_index);
  // The same rollout and losses without a gradient or an update (no augmentation when
  // `augment` is false).
  UpdateStats evaluate(std::span<const ClipRef> batch, int stage, std::uint64_t update_index,
                       bool augment = false);

 private:
  void make_residual_flows(const engine::nn::NetworkConfig& config);
  struct Worker;
  struct Pass;
  class Rollout;
  UpdateStats run(std::span<const ClipRef> batch, int stage, std::uint64_t update_index, bool train,
                  bool augment);
  losses::LossWeights stage_weights(int stage) const;
  void check_clips(std::span<const ClipRef> batch) const;
  void start_workers(bool train);
  UpdateStats mean_stats(std::size_t parts) const;
  double gather_gradients(std::size_t parts);

  TrainerOptions options_;
  const std::vector<TrainSequence>* data_;
  std::unique_ptr<engine::nn::Network> net_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::unique_ptr<ResumableAdam> adam_;
  // Residual flow inputs (model.flow_input=residual): [sequence][0 real, 1 measured][frame], the
  // same for every update (the track a clip sees is one of the two, and the perturbation turns
  // the world, which the frame-to-frame rotation does not see), so they are made once here
  // instead of at every step (about 1.4 ms a frame pair, ten times a plain update's cost); the
  // data must therefore not change after construction.
  std::vector<std::array<std::vector<std::vector<float>>, 2>> residual_flows_;
};

}  // namespace dvs::core::training
