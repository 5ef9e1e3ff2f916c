#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/training/training_plan.hpp"
#include "dvs/engine/io/weights_file.hpp"

// One training run over a plan: the clip pools and their checks, the schedule (stage, learning
// rate, seeded batch draw of each update), the checkpoint with its Adam moments in PATH.adam, and
// resuming from one. Each update is reported through a callback, so the caller only prints, logs
// and plots.
namespace dvs::core::training {

struct UpdateReport {
  std::uint64_t update = 0;  // 0-based
  std::uint64_t total = 0;   // updates in the whole plan
  int stage = 1;
  float lr = 0.0f;
  UpdateStats stats;
  double seconds = 0.0;  // the update's own time
  bool clipped = false;  // the gradient norm was over the plan's clip_grad
};

// A checkpoint's next update (train.update); std::runtime_error naming `path` without it.
std::uint64_t checkpoint_update(const engine::io::WeightFile& checkpoint, const std::string& path);

class TrainingRun {
 public:
  // `data` must outlive the run. Throws std::runtime_error when no clip of the plan's length
  // fits the data with the model's input window (with flows for every frame when the model or
  // stage 3 needs them).
  TrainingRun(const engine::nn::NetworkConfig& config, const model::ModelOptions& model,
              const TrainingPlan& plan, std::vector<TrainSequence>* data);
  ~TrainingRun();

  std::size_t sensor_clips() const { return sensor_clips_.size(); }
  std::size_t flow_clips() const { return flow_clips_.size(); }

  // Continues from checkpoint `path` (already read): its weights, its next update
  // (checkpoint_update) and its Adam moments from PATH.adam. Returns false when that
  // file is missing, and Adam restarts from zero moments.
  bool resume(const engine::io::WeightFile& checkpoint, const std::string& path);
  std::uint64_t next_update() const { return next_; }

  struct Checkpoints {
    std::string path;
    int every = 50;  // updates between checkpoints
    Overwrite policy = Overwrite::kYes;
    std::function<void()> saved;  // after each checkpoint but the last (the caller's plot)
  };
  // Runs up to `max_updates` updates (< 1: to the plan's end), reporting each, checkpointing every
  // `checkpoints.every` and at the end. Throws std::runtime_error when the loss becomes
  // non-finite. Returns the number of updates run.
  std::uint64_t run(long max_updates, const Checkpoints& checkpoints,
                    const std::function<void(const UpdateReport&)>& on_update);

  // The weights with the model's and the plan's header and train.update = next_update(); with
  // `moments`, the Adam state beside them in PATH.adam. Each file is written under a temporary
  // name and renamed (core::OutputFile).
  void save(const std::string& path, bool moments, Overwrite policy) const;

  const TrainerOptions& options() const { return options_; }

 private:
  TrainingPlan plan_;
  TrainerOptions options_;
  std::vector<ClipRef> sensor_clips_, flow_clips_;
  std::unique_ptr<Trainer> trainer_;
  std::uint64_t next_ = 0;
};

}  // namespace dvs::core::training
