// dvs_train: trains the stabilization network from scratch, unsupervised, in the three stages
// of docs/architecture.md §5. See --help.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dvs/core/model/input_window.hpp"
#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/training/evaluate.hpp"
#include "dvs/core/training/gyro_corruption.hpp"
#include "dvs/core/training/synthetic.hpp"
#include "dvs/core/training/trainer.hpp"
#include "dvs/engine/io/weights_file.hpp"
#include "dvs/engine/nn/init.hpp"
#include "dvs/tools/cli.hpp"
#include "dvs/video/training/loss_plot.hpp"
#include "dvs/video/training/training_data.hpp"
#include "options.hpp"

namespace {

using namespace dvs;
using core::training::ClipRef;
using core::training::TrainSequence;

using tools::UsageError;
using train_tool::Args;

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.5g", v);
  return b;
}

// A resumed run continues the checkpoint's schedule: each train.* value it stored replaces the
// option's default; an option given with another value is refused (it would change the run
// half-way: the learning-rate halving, the stage boundaries, the batches drawn).
void adopt_schedule(const engine::io::WeightFile& checkpoint, const std::string& path, Args& a) {
  const auto& h = checkpoint.header;
  const auto adopt = [&](const char* key, const char* option, const std::string& current,
                         const std::function<void(const std::string&)>& set) {
    const auto it = h.find(key);
    if (it == h.end()) {
      return;
    }
    if (a.given.count(option) && current != it->second) {
      throw UsageError(std::string(option) + " " + current + " differs from the checkpoint's " +
                       it->second + " (" + path +
                       "): a resumed run continues the checkpoint's schedule; drop " + option);
    }
    try {
      set(it->second);
    } catch (const std::exception&) {
      throw std::runtime_error(path + ": bad " + key + " '" + it->second + "'");
    }
  };
  const auto whole = [](auto& field) {
    return [&field](const std::string& v) {
      field = static_cast<std::remove_reference_t<decltype(field)>>(std::stoull(v));
    };
  };
  const auto real = [](double& field) {
    return [&field](const std::string& v) { field = std::stod(v); };
  };
  const std::string stages = std::to_string(a.stages[0]) + "," + std::to_string(a.stages[1]) + "," +
                             std::to_string(a.stages[2]);
  adopt("train.stages", "--stages", stages, [&](const std::string& v) {
    std::vector<int> parsed;
    std::stringstream ss(v);
    std::string part;
    while (std::getline(ss, part, ',')) {
      parsed.push_back(std::stoi(part));
    }
    if (parsed.size() != 3 || parsed[0] < 0 || parsed[1] < 0 || parsed[2] < 0) {
      throw std::invalid_argument(v);
    }
    a.stages = parsed;
  });
  adopt("train.batch", "--batch", std::to_string(a.batch), whole(a.batch));
  adopt("train.clip", "--clip", std::to_string(a.clip), whole(a.clip));
  adopt("train.seed", "--seed", std::to_string(a.seed), whole(a.seed));
  adopt("train.lr", "--lr", fmt(a.lr), real(a.lr));
  adopt("train.wd", "--wd", fmt(a.wd), real(a.wd));
  adopt("train.centring", "--centring", fmt(a.centring), real(a.centring));
  adopt("train.centring_sigma", "--centring-sigma", fmt(a.centring_sigma), real(a.centring_sigma));
  adopt("train.flow_weight", "--flow-weight", fmt(a.flow_weight), real(a.flow_weight));
  adopt("train.c1_weight", "--c1-weight", fmt(a.c1_weight), real(a.c1_weight));
  adopt("train.c2_weight", "--c2-weight", fmt(a.c2_weight), real(a.c2_weight));
  adopt("train.protrusion_inset", "--protrusion-inset", fmt(a.protrusion_inset),
        real(a.protrusion_inset));
  adopt("train.protrusion_margin", "--protrusion-margin", fmt(a.protrusion_margin),
        real(a.protrusion_margin));
  // Written only by runs that set them, so older checkpoints resume with them off.
  adopt("train.clip_grad", "--clip-grad", fmt(a.clip_grad), real(a.clip_grad));
  adopt("train.adamw", "--adamw", a.adamw ? "1" : "0",
        [&](const std::string& v) { a.adamw = v == "1"; });
  adopt("train.gyro_corrupt", "--gyro-corrupt",
        a.gyro_corrupt.empty()
            ? std::string()
            : core::training::to_string(core::training::parse_gyro_corruption(a.gyro_corrupt)),
        [&](const std::string& v) { a.gyro_corrupt = v; });
}

int run(Args a) {
  const auto t_start = std::chrono::steady_clock::now();

  // Model shape: from the checkpoint when resuming, else from the options.
  engine::nn::NetworkConfig config = core::model::network_config_for_flow(a.flow_h, a.flow_w);
  config.lstm_hidden = a.lstm_hidden;
  config.fc_hidden = a.fc_hidden;
  config.code = a.code;
  core::training::TrainerOptions to;
  to.model.use_flow = !a.sensor_only;
  to.model.flow_input = core::model::flow_input_kind_from_string(a.flow_input);
  to.model.history.past_real = a.past_real;
  to.model.history.future_real = a.future_real;
  if (!a.gaussian_base.empty()) {
    to.model.base = train_tool::parse_gaussian_base(a.gaussian_base);
  }
  config.pose_features = static_cast<int>(core::model::pose_feature_count(to.model.history));
  to.model.output.soft_threshold = a.soft_threshold.value_or(core::kReferenceSoftThreshold);
  std::uint64_t start_update = 0;
  std::optional<engine::io::WeightFile> resumed;
  if (!a.resume.empty()) {
    resumed = engine::io::load_weights(a.resume);
    adopt_schedule(*resumed, a.resume, a);
    config = engine::nn::NetworkConfig::from_map(resumed->header);
    to.model = core::model::model_options_from_header(resumed->header);
    const core::HistoryParams& h = to.model.history;
    const core::HistoryParams defaults;
    if ((a.past_real != defaults.past_real && a.past_real != h.past_real) ||
        (a.future_real != defaults.future_real && a.future_real != h.future_real)) {
      throw std::invalid_argument("--past-real/--future-real: " + a.resume + " was trained with " +
                                  std::to_string(h.past_real) + "/" +
                                  std::to_string(h.future_real) + " real poses");
    }
    if (a.soft_threshold) {
      to.model.output.soft_threshold = *a.soft_threshold;
    }
    const auto given_base = a.given.count("--gaussian-base")
                                ? std::optional(train_tool::parse_gaussian_base(a.gaussian_base))
                                : std::nullopt;
    if (given_base && (!to.model.base || given_base->sigma_ns != to.model.base->sigma_ns ||
                       given_base->lookahead_ns != to.model.base->lookahead_ns)) {
      throw UsageError("--gaussian-base " + a.gaussian_base + " differs from the checkpoint's (" +
                       a.resume + "): a resumed run continues the checkpoint's model; drop it");
    }
    if (a.given.count("--flow-input") &&
        core::model::flow_input_kind_from_string(a.flow_input) != to.model.flow_input) {
      throw UsageError("--flow-input " + a.flow_input + " differs from the checkpoint's " +
                       core::model::to_string(to.model.flow_input) + " (" + a.resume +
                       "): a resumed run continues the checkpoint's model; drop --flow-input");
    }
    const auto it = resumed->header.find("train.update");
    if (it == resumed->header.end()) {
      throw std::runtime_error(a.resume + ": not a dvs_train checkpoint (no train.update)");
    }
    start_update = std::stoull(it->second);
  }
  config.validate();
  const bool use_flow = to.model.use_flow;

  // Data.
  std::vector<TrainSequence> data;
  video::training::FlowSettings fs;
  fs.w = config.in_w;
  fs.h = config.in_h;
  fs.cache_dir = a.flow_cache;
  // Decoding videos for flows costs minutes: only where something reads them.
  fs.from_video = use_flow || a.stages[2] > 0 || !a.evaluate.empty();
  fs.dis_width = a.flow_width;
  fs.preset = a.flow_preset;
  video::training::FlowLoadStats flow_stats;
  fs.stats = &flow_stats;
  const auto settings_of = [&](const std::string& d) {
    video::training::RecordingSettings s;
    if (auto it = a.calibration.find(d); it != a.calibration.end()) {
      s.hints.calibration = it->second;
    }
    s.hints.focal_px = a.focal_px;
    return s;
  };
  for (const auto& d : a.paper) {
    data.push_back(video::training::load_paper_folder(d, fs, settings_of(d)));
  }
  for (const auto& d : a.phone) {
    data.push_back(video::training::load_phone_capture(d, settings_of(d)));
  }
  for (std::size_t i = 0; i < a.gcsv.size(); ++i) {
    const std::string video =
        a.gcsv_video[i].empty() ? video::training::video_beside_gcsv(a.gcsv[i]) : a.gcsv_video[i];
    if (!video.empty()) {
      data.push_back(
          video::training::load_gcsv_video(a.gcsv[i], video, fs, settings_of(a.gcsv[i])));
    } else {
      data.push_back(video::training::load_gcsv(
          a.gcsv[i], a.gcsv_fps, core::Intrinsics{1511.8, 1511.8, 960.0, 540.0, 1920, 1080},
          settings_of(a.gcsv[i])));
    }
  }
  if (flow_stats.cache_hits + flow_stats.cache_misses > 0) {
    std::cout << "flows from videos: " << flow_stats.cache_misses << " computed, "
              << flow_stats.cache_hits << " from the cache, " << fmt(flow_stats.seconds) << " s\n";
  }
  for (int s = 0; s < a.synthetic; ++s) {
    core::training::SyntheticOptions so;
    so.seed = a.seed * 1000 + static_cast<std::uint64_t>(s) + 1;
    so.seconds = 12.0;
    if (use_flow || a.stages[2] > 0) {  // flows only where something reads them
      so.flow_w = config.in_w;
      so.flow_h = config.in_h;
    }
    data.push_back(core::training::synthetic_sequence(so));
  }
  if (!a.evaluate.empty()) {
    std::vector<core::training::EvalInput> inputs;
    for (std::size_t i = 0; i < data.size(); ++i) {
      core::training::EvalInput in;
      in.sequence = &data[i];
      if (i < a.paper.size()) {
        const auto truth = std::filesystem::path(a.paper[i]) / "intended_per_frame.csv";
        if (std::filesystem::exists(truth)) {
          in.truth_csv = truth.string();
        }
      }
      inputs.push_back(in);
    }
    core::training::evaluate_model(a.evaluate, inputs, a.soft_threshold, std::cout);
    return 0;
  }
  if (to.model.base) {
    std::cout << "base: online Gaussian, sigma " << to.model.base->sigma_ns / 1'000'000
              << " ms, look-ahead " << to.model.base->lookahead_ns / 1'000'000
              << " ms (the network's step corrects it)\n";
  }
  const core::training::GyroCorruption corruption =
      core::training::parse_gyro_corruption(a.gyro_corrupt);
  if (corruption.enabled()) {
    std::cout << "gyro corruption: " << core::training::to_string(corruption) << "\n";
    for (std::size_t i = 0; i < data.size(); ++i) {
      core::training::CorruptionDraw draw;
      data[i].measured = core::training::corrupted_track(data[i].real, corruption, i, &draw);
      std::cout << "  " << data[i].name << ": offset " << fmt(draw.offset_ns * 1e-6)
                << " ms, initial bias " << fmt(draw.initial_bias_dps.x()) << ", "
                << fmt(draw.initial_bias_dps.y()) << ", " << fmt(draw.initial_bias_dps.z())
                << " deg/s\n";
    }
  }
  std::size_t with_flow = 0;
  for (const auto& s : data) {
    std::size_t pairs = 0;
    for (std::size_t k = 0; k < s.flows.size(); ++k) {
      pairs += s.has_flow(k) ? 1 : 0;
    }
    with_flow += pairs > 0 ? 1 : 0;
    std::cout << "data: " << s.name << ": " << s.frame_times.size() << " frames, "
              << s.real.samples().size() << " poses, " << pairs << " flow pairs\n";
  }
  to.clip_length = a.clip;
  to.threads = a.threads;
  to.adam.lr = static_cast<float>(a.lr);
  to.adam.weight_decay = static_cast<float>(a.wd);
  to.adam.decoupled = a.adamw;
  to.perturb_deg = a.perturb;
  to.centring_weight = a.centring;
  to.centring_sigma_steps = a.centring_sigma;
  to.flow_weight = a.flow_weight;
  to.c1_weight = a.c1_weight;
  to.c2_weight = a.c2_weight;
  to.protrusion.inset = a.protrusion_inset;
  to.protrusion.margin = a.protrusion_margin;
  to.clip_grad_norm = a.clip_grad;
  to.measured_probability = corruption.probability;
  to.seed = a.seed;
  const core::model::InputWindow window = core::model::input_window(to.model);
  const auto sensor_clips = core::training::clip_starts(data, a.clip, window, false, a.stride);
  const auto flow_clips = core::training::clip_starts(data, a.clip, window, true, a.stride);
  const auto& model_clips = use_flow ? flow_clips : sensor_clips;
  if (model_clips.empty()) {
    throw std::runtime_error(use_flow ? "no clip of " + std::to_string(a.clip) +
                                            " frames has flows for every frame (use "
                                            "--sensor-only for gyro-only data)"
                                      : "no clip of " + std::to_string(a.clip) +
                                            " frames fits in the data with its pose history");
  }
  if (a.stages[2] > 0 && flow_clips.empty()) {
    throw std::runtime_error("stage 3 needs flows, and no clip has them");
  }
  std::cout << "clips: " << sensor_clips.size() << " (sensor), " << flow_clips.size()
            << " (with flow), " << with_flow << " sequences with flow\n";
  std::cout << "optimizer: " << (a.adamw ? "AdamW, decoupled" : "Adam, L2") << " weight decay "
            << fmt(a.wd) << ", lr " << fmt(a.lr) << "\n";

  core::training::Trainer trainer(config, to, &data);
  if (resumed) {
    engine::io::load_into(*resumed, trainer.network(), a.resume);
    const std::string moments = a.resume + ".adam";
    if (std::filesystem::exists(moments)) {
      trainer.optimizer().load_state(engine::io::load_weights(moments), moments);
    } else {
      std::cerr << "dvs_train: warning: " << moments
                << " is missing; Adam restarts from zero moments\n";
    }
  }
  const std::uint64_t total = static_cast<std::uint64_t>(a.stages[0]) + a.stages[1] + a.stages[2];
  auto stage_of = [&](std::uint64_t u) {
    return u < static_cast<std::uint64_t>(a.stages[0])                 ? 1
           : u < static_cast<std::uint64_t>(a.stages[0] + a.stages[1]) ? 2
                                                                       : 3;
  };

  // Log (appended when resuming).
  const bool append = resumed.has_value() && std::filesystem::exists(a.log);
  std::ofstream log(a.log, append ? std::ios::app : std::ios::trunc);
  if (!log) {
    throw std::runtime_error("cannot write the log " + a.log);
  }
  if (!append) {
    log << "update,stage,lr,total";
    for (int t = 0; t < core::losses::kLossTerms; ++t) {
      log << ',' << core::losses::loss_name(t);
    }
    log << ",grad_norm,seconds\n";
  }
  std::vector<video::training::Series> series(core::losses::kLossTerms + 1);
  series[0].name = "total";
  std::vector<video::training::Marker> stage_markers;
  if (a.stages[1] > 0) {
    stage_markers.push_back({a.stages[0] + 0.5, "stage 2"});
  }
  if (a.stages[2] > 0) {
    stage_markers.push_back({a.stages[0] + a.stages[1] + 0.5, "stage 3"});
  }
  for (int t = 0; t < core::losses::kLossTerms; ++t) {
    series[static_cast<std::size_t>(t) + 1].name = core::losses::loss_name(t);
  }

  auto save = [&](const std::string& path, std::uint64_t next_update) {
    std::map<std::string, std::string> extra = core::model::model_header(to.model);
    extra["train.update"] = std::to_string(next_update);
    extra["train.stages"] = std::to_string(a.stages[0]) + "," + std::to_string(a.stages[1]) + "," +
                            std::to_string(a.stages[2]);
    extra["train.batch"] = std::to_string(a.batch);
    extra["train.clip"] = std::to_string(a.clip);
    extra["train.seed"] = std::to_string(a.seed);
    extra["train.lr"] = fmt(a.lr);
    extra["train.wd"] = fmt(a.wd);
    extra["train.centring"] = fmt(a.centring);
    extra["train.centring_sigma"] = fmt(a.centring_sigma);
    extra["train.flow_weight"] = fmt(a.flow_weight);
    extra["train.c1_weight"] = fmt(a.c1_weight);
    extra["train.c2_weight"] = fmt(a.c2_weight);
    extra["train.protrusion_inset"] = fmt(a.protrusion_inset);
    extra["train.protrusion_margin"] = fmt(a.protrusion_margin);
    if (a.clip_grad > 0.0) {
      extra["train.clip_grad"] = fmt(a.clip_grad);
    }
    if (a.adamw) {
      extra["train.adamw"] = "1";
    }
    if (corruption.enabled()) {
      extra["train.gyro_corrupt"] = core::training::to_string(corruption);
    }
    engine::io::save_weights(path + ".tmp", engine::io::network_weights(trainer.network(), extra));
    std::filesystem::rename(path + ".tmp", path);
    if (path == a.checkpoint) {  // the moments, so that --resume continues exactly
      engine::io::save_weights(path + ".adam.tmp", trainer.optimizer().state());
      std::filesystem::rename(path + ".adam.tmp", path + ".adam");
    }
  };

  const std::uint64_t end =
      a.max_updates > 0 ? std::min(total, start_update + static_cast<std::uint64_t>(a.max_updates))
                        : total;
  std::uint64_t clipped_updates = 0;
  for (std::uint64_t u = start_update; u < end; ++u) {
    const int stage = stage_of(u);
    const float lr = static_cast<float>(u >= total / 2 ? a.lr / 2 : a.lr);
    trainer.set_lr(lr);
    const auto& pool = (stage == 3 || use_flow) ? flow_clips : sensor_clips;
    engine::nn::Rng rng(a.seed ^ ((u + 1) * 0xA24BAED4963EE407ULL));
    std::vector<ClipRef> batch;
    for (int b = 0; b < a.batch; ++b) {
      batch.push_back(pool[static_cast<std::size_t>(rng.next_u64() % pool.size())]);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const core::training::UpdateStats st = trainer.update(batch, stage, u);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!std::isfinite(st.total)) {
      throw std::runtime_error("the loss became non-finite at update " + std::to_string(u) +
                               " (try a lower --lr or --clip-grad)");
    }
    std::cout << "update " << u + 1 << "/" << total << " stage " << stage << " lr " << fmt(lr)
              << " total " << fmt(st.total);
    log << u + 1 << ',' << stage << ',' << fmt(lr) << ',' << fmt(st.total);
    series[0].x.push_back(static_cast<double>(u + 1));
    series[0].y.push_back(st.total);
    for (int t = 0; t < core::losses::kLossTerms; ++t) {
      const double v = st.terms[static_cast<std::size_t>(t)];
      std::cout << ' ' << core::losses::loss_name(t) << ' ' << fmt(v);
      log << ',' << fmt(v);
      series[static_cast<std::size_t>(t) + 1].x.push_back(static_cast<double>(u + 1));
      series[static_cast<std::size_t>(t) + 1].y.push_back(v);
    }
    const bool clipped = a.clip_grad > 0.0 && st.grad_norm > a.clip_grad;
    clipped_updates += clipped ? 1 : 0;
    std::cout << " |g| " << fmt(st.grad_norm) << " " << fmt(sec) << " s"
              << (clipped ? " clipped" : "") << "\n"
              << std::flush;
    log << ',' << fmt(st.grad_norm) << ',' << fmt(sec) << '\n' << std::flush;
    if ((u + 1) % static_cast<std::uint64_t>(a.checkpoint_every) == 0) {
      save(a.checkpoint, u + 1);
      video::training::write_loss_plot(a.plot, series, "dvs_train " + a.out, stage_markers);
    }
  }
  save(a.checkpoint, end);
  save(a.out, end);
  video::training::write_loss_plot(a.plot, series, "dvs_train " + a.out, stage_markers);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::cout << "wrote " << a.out << " (" << std::filesystem::file_size(a.out) << " bytes), "
            << a.log << ", " << a.plot << " in " << fmt(wall) << " s\n";
  if (a.clip_grad > 0.0) {
    std::cout << "gradient clipped to norm " << fmt(a.clip_grad) << " in " << clipped_updates
              << " of " << end - start_update << " updates\n";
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
