#include "dvs/core/training/training_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "dvs/core/model/input_window.hpp"

namespace dvs::core::training {

std::uint64_t checkpoint_update(const engine::io::WeightFile& checkpoint, const std::string& path) {
  const auto it = checkpoint.header.find("train.update");
  if (it == checkpoint.header.end()) {
    throw std::runtime_error(path + ": not a dvs_train checkpoint (no train.update)");
  }
  return std::stoull(it->second);
}

TrainingRun::TrainingRun(const engine::nn::NetworkConfig& config, const model::ModelOptions& model,
                         const TrainingPlan& plan, std::vector<TrainSequence>* data)
    : plan_(plan), options_(trainer_options(plan, model)) {
  const model::InputWindow window = model::input_window(model);
  sensor_clips_ = clip_starts(*data, plan.clip, window, false, plan.stride);
  flow_clips_ = clip_starts(*data, plan.clip, window, true, plan.stride);
  const bool use_flow = model.use_flow;
  if ((use_flow ? flow_clips_ : sensor_clips_).empty()) {
    throw std::runtime_error(use_flow ? "no clip of " + std::to_string(plan.clip) +
                                            " frames has flows for every frame (use "
                                            "--sensor-only for gyro-only data)"
                                      : "no clip of " + std::to_string(plan.clip) +
                                            " frames fits in the data with its pose history");
  }
  if (plan.stages[2] > 0 && flow_clips_.empty()) {
    throw std::runtime_error("stage 3 needs flows, and no clip has them");
  }
  trainer_ = std::make_unique<Trainer>(config, options_, data);
}

TrainingRun::~TrainingRun() = default;

bool TrainingRun::resume(const engine::io::WeightFile& checkpoint, const std::string& path) {
  next_ = checkpoint_update(checkpoint, path);
  engine::io::load_into(checkpoint, trainer_->network(), path);
  const std::string moments = path + ".adam";
  if (!std::filesystem::exists(moments)) {
    return false;
  }
  trainer_->optimizer().load_state(engine::io::load_weights(moments), moments);
  return true;
}

std::uint64_t TrainingRun::run(long max_updates, const Checkpoints& checkpoints,
                               const std::function<void(const UpdateReport&)>& on_update) {
  const std::uint64_t total = plan_.total();
  const std::uint64_t start = next_;
  const std::uint64_t end =
      max_updates > 0 ? std::min(total, start + static_cast<std::uint64_t>(max_updates)) : total;
  for (std::uint64_t u = start; u < end; ++u) {
    UpdateReport r;
    r.update = u;
    r.total = total;
    r.stage = plan_.stage_of(u);
    r.lr = plan_.lr_at(u);
    trainer_->set_lr(r.lr);
    const auto& pool = (r.stage == 3 || options_.model.use_flow) ? flow_clips_ : sensor_clips_;
    const std::vector<ClipRef> batch = plan_.draw_batch(pool, u);
    const auto t0 = std::chrono::steady_clock::now();
    r.stats = trainer_->update(batch, r.stage, u);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!std::isfinite(r.stats.total)) {
      throw std::runtime_error("the loss became non-finite at update " + std::to_string(u) +
                               " (try a lower --lr or --clip-grad)");
    }
    r.clipped = plan_.clip_grad > 0.0 && r.stats.grad_norm > plan_.clip_grad;
    next_ = u + 1;
    on_update(r);
    if (next_ % static_cast<std::uint64_t>(checkpoints.every) == 0) {
      save(checkpoints.path, true, checkpoints.policy);
      if (checkpoints.saved) {
        checkpoints.saved();
      }
    }
  }
  save(checkpoints.path, true, checkpoints.policy);
  return end - start;
}

void TrainingRun::save(const std::string& path, bool moments, Overwrite policy) const {
  std::map<std::string, std::string> header = model::model_header(options_.model);
  header.merge(plan_header(plan_));
  header["train.update"] = std::to_string(next_);
  const auto write = [policy](const std::string& target, const engine::io::WeightFile& file) {
    const std::vector<std::uint8_t> bytes = engine::io::encode_weights(file);
    write_file_safely(target, std::string(bytes.begin(), bytes.end()), policy);
  };
  write(path, engine::io::network_weights(trainer_->network(), header));
  if (moments) {  // so that --resume continues exactly
    write(path + ".adam", trainer_->optimizer().state());
  }
}

}  // namespace dvs::core::training
