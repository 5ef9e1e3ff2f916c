// dvs_train: trains the stabilization network from scratch, unsupervised, in the three stages
// of docs/architecture.md §5. See --help. Options -> core::training (the plan, the run, the
// checkpoint) and video::training (the data) -> the console, the CSV log and the loss plot.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/training/evaluate.hpp"
#include "dvs/core/training/gyro_corruption.hpp"
#include "dvs/core/training/training_outputs.hpp"
#include "dvs/core/training/training_run.hpp"
#include "dvs/engine/io/weights_file.hpp"
#include "dvs/tools/cli.hpp"
#include "dvs/video/training/loss_plot.hpp"
#include "dvs/video/training/training_data.hpp"
#include "options.hpp"

namespace {

using namespace dvs;
using core::training::TrainingPlan;
using core::training::TrainSequence;
using tools::UsageError;
using train_tool::Args;

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.5g", v);
  return b;
}

// Every data option's recordings, in the order paper, phone, gcsv, synthetic.
std::vector<TrainSequence> load_data(const Args& a, const engine::nn::NetworkConfig& config,
                                     bool use_flow) {
  video::training::TrainingInputs in;
  in.paper = a.paper;
  in.phone = a.phone;
  in.gcsv = a.gcsv;
  in.gcsv_video = a.gcsv_video;
  in.calibration = a.calibration;
  in.focal_px = a.focal_px;
  in.gcsv_fps = a.gcsv_fps;
  in.synthetic = a.synthetic;
  in.synthetic_seed = a.plan.seed;
  in.synthetic_flows = use_flow || a.plan.stages[2] > 0;  // flows only where something reads them
  video::training::FlowSettings fs;
  fs.w = config.in_w;
  fs.h = config.in_h;
  fs.cache_dir = a.flow_cache;
  // Decoding videos for flows costs minutes: only where something reads them.
  fs.from_video = in.synthetic_flows || !a.evaluate.empty();
  fs.dis_width = a.flow_width;
  fs.preset = a.flow_preset;
  video::training::FlowLoadStats stats;
  fs.stats = &stats;
  std::vector<TrainSequence> data = video::training::load_training_data(in, fs);
  if (stats.cache_hits + stats.cache_misses > 0) {
    std::cout << "flows from videos: " << stats.cache_misses << " computed, " << stats.cache_hits
              << " from the cache, " << fmt(stats.seconds) << " s\n";
  }
  return data;
}

// Gyro corruption's draws, then each sequence; returns how many have flows.
std::size_t describe_data(const TrainingPlan& plan, std::vector<TrainSequence>& data) {
  const auto corruption = core::training::parse_gyro_corruption(plan.gyro_corrupt);
  if (corruption.enabled()) {
    std::cout << "gyro corruption: " << core::training::to_string(corruption) << "\n";
    const auto draws = core::training::corrupt_measured_tracks(data, corruption);
    for (std::size_t i = 0; i < data.size(); ++i) {
      std::cout << "  " << data[i].name << ": offset " << fmt(draws[i].offset_ns * 1e-6)
                << " ms, initial bias " << fmt(draws[i].initial_bias_dps.x()) << ", "
                << fmt(draws[i].initial_bias_dps.y()) << ", " << fmt(draws[i].initial_bias_dps.z())
                << " deg/s\n";
    }
  }
  std::size_t with_flow = 0;
  for (const auto& s : data) {
    with_flow += s.flow_pairs() > 0 ? 1 : 0;
    std::cout << "data: " << s.name << ": " << s.frame_times.size() << " frames, "
              << s.real.samples().size() << " poses, " << s.flow_pairs() << " flow pairs\n";
  }
  return with_flow;
}

// The CSV log (continued when resuming) and the loss plot's series, one per update.
class Progress {
 public:
  Progress(const Args& a, const TrainingPlan& plan, bool resumed) : a_(a), curves_(plan.stages) {
    if (resumed && std::filesystem::exists(a.log)) {
      log_ << std::ifstream(a.log, std::ios::binary).rdbuf();
    } else {
      log_ << "update,stage,lr,total";
      for (int t = 0; t < core::losses::kLossTerms; ++t) {
        log_ << ',' << core::losses::loss_name(t);
      }
      log_ << ",grad_norm,seconds\n";
    }
  }

  void add(const core::training::UpdateReport& r) {
    curves_.add(r.update + 1, r.stats);
    std::cout << "update " << r.update + 1 << "/" << r.total << " stage " << r.stage << " lr "
              << fmt(r.lr) << " total " << fmt(r.stats.total);
    log_ << r.update + 1 << ',' << r.stage << ',' << fmt(r.lr) << ',' << fmt(r.stats.total);
    for (int t = 0; t < core::losses::kLossTerms; ++t) {
      const double v = r.stats.terms[static_cast<std::size_t>(t)];
      std::cout << ' ' << core::losses::loss_name(t) << ' ' << fmt(v);
      log_ << ',' << fmt(v);
    }
    clipped_ += r.clipped ? 1 : 0;
    std::cout << " |g| " << fmt(r.stats.grad_norm) << " " << fmt(r.seconds) << " s"
              << (r.clipped ? " clipped" : "") << "\n"
              << std::flush;
    log_ << ',' << fmt(r.stats.grad_norm) << ',' << fmt(r.seconds) << '\n';
  }

  // The log and the plot, whole (at each checkpoint and at the end).
  void write() const {
    core::write_file_safely(a_.log, log_.str(), core::Overwrite::kYes);
    curves_.write(a_.plot, "dvs_train " + a_.out);
  }
  std::uint64_t clipped() const { return clipped_; }

 private:
  const Args& a_;
  std::ostringstream log_;
  video::training::LossCurves curves_;
  std::uint64_t clipped_ = 0;
};

int run(Args a) {
  const auto t_start = std::chrono::steady_clock::now();
  // Model shape: from the checkpoint when resuming, else from the options.
  engine::nn::NetworkConfig config = core::model::network_config_for_flow(a.flow_h, a.flow_w);
  config.lstm_hidden = a.lstm_hidden;
  config.fc_hidden = a.fc_hidden;
  config.code = a.code;
  core::model::ModelOptions model;
  model.use_flow = !a.sensor_only;
  model.flow_input = core::model::flow_input_kind_from_string(a.flow_input);
  model.history.past_real = a.past_real;
  model.history.future_real = a.future_real;
  if (!a.gaussian_base.empty()) {
    model.base = train_tool::parse_gaussian_base(a.gaussian_base);
  }
  config.pose_features = static_cast<int>(core::model::pose_feature_count(model.history));
  model.output.soft_threshold = a.soft_threshold.value_or(core::kReferenceSoftThreshold);
  TrainingPlan& plan = a.plan;
  std::optional<engine::io::WeightFile> resumed;
  if (!a.resume.empty()) {
    resumed = engine::io::load_weights(a.resume);
    std::map<std::string, std::string> given;
    for (const auto& [key, option] : core::training::plan_options()) {
      if (a.given.count(option)) {
        given[key] = option;
      }
    }
    try {
      core::training::adopt_plan(resumed->header, a.resume, given, plan);
    } catch (const core::training::PlanConflict& e) {
      throw UsageError(e.what());
    }
    config = engine::nn::NetworkConfig::from_map(resumed->header);
    model = core::model::model_options_from_header(resumed->header);
    core::training::ModelRequest asked;
    const core::HistoryParams defaults;  // an option left at its default asks nothing
    if (a.past_real != defaults.past_real)
      asked.past_real = a.past_real;
    if (a.future_real != defaults.future_real)
      asked.future_real = a.future_real;
    if (a.given.count("--gaussian-base"))
      asked.base = train_tool::parse_gaussian_base(a.gaussian_base);
    asked.base_text = a.gaussian_base;
    if (a.given.count("--flow-input"))
      asked.flow_input = core::model::flow_input_kind_from_string(a.flow_input);
    try {
      core::training::check_resumed_model(model, asked, a.resume);
    } catch (const core::training::PlanConflict& e) {
      throw UsageError(e.what());
    }
    if (a.soft_threshold) {
      model.output.soft_threshold = *a.soft_threshold;
    }
    core::training::checkpoint_update(*resumed, a.resume);
  }
  config.validate();
  if (a.evaluate.empty()) {  // before any work
    std::vector<core::NamedPath> inputs;
    for (const auto& [option, paths] : {std::pair{"--paper", a.paper},
                                        {"--phone", a.phone},
                                        {"--gcsv", a.gcsv},
                                        {"--video", a.gcsv_video},
                                        {"--config", a.config_files}}) {
      for (const auto& p : paths) {
        inputs.push_back({option, p});
      }
    }
    for (const auto& [data, calibration] : a.calibration) {
      inputs.push_back({"--calibration", calibration});
    }
    a.overwrite = core::training::check_training_outputs(
        {a.out, a.log, a.plot, a.checkpoint, a.overwrite, a.resume}, inputs);
  }

  std::vector<TrainSequence> data = load_data(a, config, model.use_flow);
  if (!a.evaluate.empty()) {
    core::training::evaluate_model(a.evaluate, core::training::evaluation_inputs(data, a.paper),
                                   a.soft_threshold, std::cout);
    return 0;
  }
  if (model.base) {
    std::cout << "base: online Gaussian, sigma " << model.base->sigma_ns / 1'000'000
              << " ms, look-ahead " << model.base->lookahead_ns / 1'000'000
              << " ms (the network's step corrects it)\n";
  }
  const std::size_t with_flow = describe_data(plan, data);
  core::training::TrainingRun run(config, model, plan, &data);
  std::cout << "clips: " << run.sensor_clips() << " (sensor), " << run.flow_clips()
            << " (with flow), " << with_flow << " sequences with flow\n";
  std::cout << "optimizer: " << (plan.adamw ? "AdamW, decoupled" : "Adam, L2") << " weight decay "
            << fmt(plan.wd) << ", lr " << fmt(plan.lr) << "\n";
  if (resumed && !run.resume(*resumed, a.resume)) {
    std::cerr << "dvs_train: warning: " << a.resume
              << ".adam is missing; Adam restarts from zero moments\n";
  }
  Progress progress(a, plan, resumed.has_value());
  const std::uint64_t ran =
      run.run(a.max_updates,
              {a.checkpoint, a.checkpoint_every, core::Overwrite::kYes, [&] { progress.write(); }},
              [&](const core::training::UpdateReport& r) { progress.add(r); });
  run.save(a.out, false, a.overwrite);
  progress.write();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::cout << "wrote " << a.out << " (" << std::filesystem::file_size(a.out) << " bytes), "
            << a.log << ", " << a.plot << " in " << fmt(wall) << " s\n";
  if (plan.clip_grad > 0.0) {
    std::cout << "gradient clipped to norm " << fmt(plan.clip_grad) << " in " << progress.clipped()
              << " of " << ran << " updates\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (const auto status = train_tool::parse_args(argc, argv, a))
    return *status;
  return tools::run_tool("dvs_train", [&] { return run(std::move(a)); });
}
