#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dvs/core/training/sequence.hpp"
#include "dvs/core/training/trainer.hpp"

// A training run's schedule: the stage lengths, the batch and clip, the learning rate and its
// halving, the seed of the batch draw, and the loss and optimizer settings a checkpoint stores
// with them (train.* keys), so that a resumed run continues exactly where it stopped.
namespace dvs::core::training {

struct TrainingPlan {
  std::array<int, 3> stages{300, 150, 0};  // updates in stages 1, 2, 3
  int batch = 16;
  int clip = 50;     // frames per clip
  int stride = 5;    // clip start stride in frames (not stored: it only picks the pool)
  double lr = 1e-4;  // halved from update total() / 2 on
  std::uint64_t seed = 1;
  double wd = 1e-4;
  bool adamw = false;  // decoupled weight decay instead of Adam's L2 term
  double centring = 0.0, centring_sigma = 2.5;
  double flow_weight = TrainerOptions{}.flow_weight;
  double c1_weight = TrainerOptions{}.c1_weight, c2_weight = TrainerOptions{}.c2_weight;
  double protrusion_inset = losses::ProtrusionOptions{}.inset;
  double protrusion_margin = losses::ProtrusionOptions{}.margin;
  double clip_grad = 0.0;    // 0: off
  std::string gyro_corrupt;  // parse_gyro_corruption's spec; empty: off
  // Not stored: they do not change what a run computes (threads) or are the run's own choice.
  double perturb_deg = 6.0;
  int threads = 2;

  std::uint64_t total() const;
  int stage_of(std::uint64_t update) const;  // 1..3
  float lr_at(std::uint64_t update) const;
  // The clips of `update`: `batch` draws from `pool`, seeded by the seed and the update.
  std::vector<ClipRef> draw_batch(const std::vector<ClipRef>& pool, std::uint64_t update) const;
};

// The Trainer's options for this plan and model.
TrainerOptions trainer_options(const TrainingPlan& plan, const model::ModelOptions& model);

// The plan's train.* header keys (clip_grad, adamw and gyro_corrupt only when set, so that older
// checkpoints resume with them off), values as "%.5g" for the reals.
std::map<std::string, std::string> plan_header(const TrainingPlan& plan);

// A value the user gave that differs from the checkpoint's: resuming would change the run
// half-way (the learning-rate halving, the stage boundaries, the batches drawn).
class PlanConflict : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Resuming: each train.* value the checkpoint `path` stored replaces the plan's. `given` maps the
// train.* keys of the values the user set to the option that set them ("train.lr" -> "--lr"); one
// of those with another value throws PlanConflict naming the option. A stored value that does not
// parse throws std::runtime_error naming the file and the key.
void adopt_plan(const std::map<std::string, std::string>& checkpoint_header,
                const std::string& path, const std::map<std::string, std::string>& given,
                TrainingPlan& plan);

// What a resumed run's options ask of the model; unset: not asked.
struct ModelRequest {
  std::optional<int> past_real, future_real;
  std::optional<model::ModelOptions::GaussianBase> base;
  std::string base_text;  // the base as the option gave it, for the message
  std::optional<model::FlowInputKind> flow_input;
};

// A resumed run continues the checkpoint's model (`stored`, read from `path`): another history
// throws std::invalid_argument, another Gaussian base or flow input PlanConflict, each naming its
// option.
void check_resumed_model(const model::ModelOptions& stored, const ModelRequest& asked,
                         const std::string& path);

// The option names of the stored keys, for `given` (train.stages -> --stages, ...).
const std::map<std::string, std::string>& plan_options();

}  // namespace dvs::core::training
