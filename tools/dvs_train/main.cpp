// dvs_train: trains the stabilization network from scratch, unsupervised, in the three stages
// of design.md §5. See --help.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "data_sources.hpp"
#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/training/synthetic.hpp"
#include "dvs/core/training/trainer.hpp"
#include "dvs/engine/io/weights_file.hpp"
#include "dvs/engine/nn/init.hpp"
#include "dvs/video/optical_flow.hpp"
#include "evaluate.hpp"
#include "loss_plot.hpp"

namespace {

using namespace dvs;
using core::training::ClipRef;
using core::training::TrainSequence;

constexpr const char* kHelp =
    R"(dvs_train - train the dvs stabilization network from scratch (unsupervised)

Data (any mix, each may repeat):
  --paper DIR          a folder in the paper's dataset layout (dvs_synth writes it); flows from
                       its flo/ and flo_back/ when present, else computed from its video
                       (DIR/*.mp4) as dvs_run computes them; the video's frame count must match
                       the frame log
  --phone DIR          a phone capture (gyro.txt + framestamp.txt), sensor-only, every logged
                       frame; its axes and clock offset come from its calibration
  --calibration FILE   the calibration (dvs_sync writes it) of the --phone, --gcsv or --paper
                       just before it (default: STEM.calib.txt / dvs.calib.txt beside it)
  --focal PX           focal length (video pixels) of --gcsv recordings whose log has none
                       (default: width / 1.27, with a warning)
  --gcsv FILE          a Gyroflow .gcsv with its video beside it (STEM.mp4/.mov/.mkv/.avi):
                       frames at the video's rate, flows computed from it; without a video,
                       frames at --gcsv-fps (default 30) and sensor-only
  --video FILE         the video of the --gcsv just before it (instead of the one beside it)
  --synthetic N        N built-in synthetic sequences with exact rotation flows (smoke runs)

Model:
  --flow-size WxH      flow input of the network (default 120x68; the reference is 480x270)
  --sensor-only        no flow input (the stage-2 model: zero flow code)
  --lstm-hidden A,B    LSTM sizes (default 512,512)   --fc-hidden N (default 256)
  --code N             flow code width (default 64)

Training:
  --stages A,B,C       updates in stages 1, 2, 3 (default 300,150,0); stage 3 needs flows
  --batch N (16)  --clip N (50)  --threads N (2)  --lr X (1e-4, halved half-way)
  --wd X (1e-4, Adam L2)  --perturb-deg X (6)  --clip-grad X (0 = off)  --seed N (1)
  --centring X         weight of the centring loss (pull toward the Gaussian-weighted mean of
                       the real poses in the window) added in stages 2 and 3 (0: the reference,
                       which is blind there to a constant offset from the real camera)
  --centring-sigma S   its Gaussian sigma in steps (2.5)
  --flow-weight X      weight of the optical-flow loss in stage 3 (0.1, the reference's)
  --c1-weight X        weight of the C1 smoothness loss in every stage (10, the reference's)
  --c2-weight X        weight of the C2 smoothness loss in every stage (200, the reference's)
  --protrusion-inset X  the protrusion loss's corners sit at X and 1 - X of the frame (0.08)
  --protrusion-margin X  and must stay in [X, 1 - X] after the warp (0.04): the reference's pair
                       allows about 4 % of the frame; a crop of zoom Z allows 0.5 - 0.5/Z
  --stride N           clip start stride in frames (default 5)

Output:
  --out FILE           final weights (default dvs_weights.dvsw)
  --log FILE           CSV log, one row per update (default <out>.csv)
  --plot FILE          PNG of the loss curves (default <out>.png)
  --checkpoint FILE    checkpoint path (default <out>.ckpt); written every --checkpoint-every
                       N updates (default 50) and at the end
  --max-updates N      stop after N updates in this run (checkpointed; --resume continues)
  --resume FILE        continue from a checkpoint (weights, Adam moments from FILE.adam,
                       schedule)
  --flow-cache DIR     cache of shrunk flows (default .dvs_flow_cache); video flows are keyed by
                       the video's stamp, --flow-size, --flow-preset, --flow-width and the OIS
  --flow-preset P      DIS preset for flows from videos: ultrafast, fast, medium (default
                       ultrafast, as dvs_run)
  --flow-width N       DIS working width for flows from videos (default 480, as dvs_run)
  --evaluate FILE       no training: path quality of weights FILE on the data (truth from a
                       paper folder's intended_per_frame.csv, as dvs_synth writes)
  --soft-threshold X   inference soft threshold: stored in the trained weights for dvs_run
                       (default 0.0006, the reference's); with --evaluate it overrides the file's
  --help
)";

struct Args {
  std::vector<std::string> paper, phone, gcsv;
  std::vector<std::string> gcsv_video;  // one per --gcsv; empty: the video beside it, if any
  std::map<std::string, std::string> calibration;  // data path -> its --calibration
  std::string last_data;
  std::optional<double> focal_px;
  std::string flow_preset = "ultrafast";
  int flow_width = 480;
  double gcsv_fps = 30.0;
  int synthetic = 0;
  int flow_w = 120, flow_h = 68;
  bool sensor_only = false;
  std::vector<int> lstm_hidden{512, 512};
  int fc_hidden = 256, code = 64;
  std::vector<int> stages{300, 150, 0};
  int batch = 16, clip = 50, threads = 2, stride = 5;
  double lr = 1e-4, wd = 1e-4, perturb = 6.0, clip_grad = 0.0, centring = 0.0, centring_sigma = 2.5,
         flow_weight = core::training::TrainerOptions{}.flow_weight,
         c1_weight = core::training::TrainerOptions{}.c1_weight,
         c2_weight = core::training::TrainerOptions{}.c2_weight,
         protrusion_inset = core::losses::ProtrusionOptions{}.inset,
         protrusion_margin = core::losses::ProtrusionOptions{}.margin;
  std::uint64_t seed = 1;
  std::string out = "dvs_weights.dvsw", log, plot, checkpoint, resume,
              flow_cache = ".dvs_flow_cache";
  int checkpoint_every = 50;
  std::string evaluate;
  std::optional<double> soft_threshold;
  long max_updates = -1;
};

[[noreturn]] void usage_error(const std::string& msg) {
  throw std::invalid_argument(msg + " (see dvs_train --help)");
}

std::vector<int> int_list(const std::string& opt, const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) {
    char* end = nullptr;
    const long v = std::strtol(part.c_str(), &end, 10);
    if (part.empty() || *end != '\0' || v < 0 || v > 100'000'000) {
      usage_error(opt + ": expected a comma-separated list of non-negative integers, got '" + text +
                  "'");
    }
    out.push_back(static_cast<int>(v));
  }
  return out;
}

double number(const std::string& opt, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) {
    usage_error(opt + ": expected a number, got '" + text + "'");
  }
  return v;
}

int positive(const std::string& opt, const std::string& text) {
  const double v = number(opt, text);
  if (v < 1 || v > 1e8 || v != std::floor(v)) {
    usage_error(opt + ": expected a positive integer, got '" + text + "'");
  }
  return static_cast<int>(v);
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string opt = argv[i];
    if (opt == "--help" || opt == "-h") {
      std::cout << kHelp;
      std::exit(0);
    }
    if (opt == "--sensor-only") {
      a.sensor_only = true;
      continue;
    }
    if (i + 1 >= argc) {
      usage_error("unknown option or missing value: " + opt);
    }
    const std::string v = argv[++i];
    if (opt == "--paper") {
      a.paper.push_back(v);
      a.last_data = v;
    } else if (opt == "--phone") {
      a.phone.push_back(v);
      a.last_data = v;
    } else if (opt == "--gcsv") {
      a.gcsv.push_back(v);
      a.gcsv_video.emplace_back();
      a.last_data = v;
    } else if (opt == "--calibration") {
      if (a.last_data.empty() || a.calibration.count(a.last_data)) {
        usage_error("--calibration " + v +
                    ": pairs with the --paper, --phone or --gcsv just before it, and there is "
                    "none without one");
      }
      if (!std::filesystem::is_regular_file(v)) {
        usage_error("--calibration " + v + ": no such file");
      }
      a.calibration[a.last_data] = v;
    } else if (opt == "--focal") {
      a.focal_px = number(opt, v);
      if (!(*a.focal_px >= 1.0 && *a.focal_px <= 1e6)) {
        usage_error("--focal must be in [1, 1e6] px, got " + v);
      }
    } else if (opt == "--video") {
      if (a.gcsv.empty() || !a.gcsv_video.back().empty()) {
        usage_error("--video " + v + ": pairs with the --gcsv just before it, and there is none " +
                    "without a video");
      }
      if (!std::filesystem::is_regular_file(v)) {
        usage_error("--video " + v + ": no such file");
      }
      a.gcsv_video.back() = v;
    } else if (opt == "--flow-preset") {
      dvs::video::parse_flow_preset(v);  // rejects an unknown name here
      a.flow_preset = v;
    } else if (opt == "--flow-width") {
      a.flow_width = positive(opt, v);
    } else if (opt == "--gcsv-fps") {
      a.gcsv_fps = number(opt, v);
    } else if (opt == "--synthetic") {
      a.synthetic = positive(opt, v);
    } else if (opt == "--flow-size") {
      const auto x = v.find('x');
      if (x == std::string::npos) {
        usage_error("--flow-size: expected WxH, got '" + v + "'");
      }
      a.flow_w = positive(opt, v.substr(0, x));
      a.flow_h = positive(opt, v.substr(x + 1));
    } else if (opt == "--lstm-hidden") {
      a.lstm_hidden = int_list(opt, v);
    } else if (opt == "--fc-hidden") {
      a.fc_hidden = positive(opt, v);
    } else if (opt == "--code") {
      a.code = positive(opt, v);
    } else if (opt == "--stages") {
      a.stages = int_list(opt, v);
      if (a.stages.size() != 3) {
        usage_error("--stages: expected three counts A,B,C");
      }
    } else if (opt == "--batch") {
      a.batch = positive(opt, v);
    } else if (opt == "--clip") {
      a.clip = positive(opt, v);
    } else if (opt == "--threads") {
      a.threads = positive(opt, v);
    } else if (opt == "--stride") {
      a.stride = positive(opt, v);
    } else if (opt == "--lr") {
      a.lr = number(opt, v);
    } else if (opt == "--wd") {
      a.wd = number(opt, v);
    } else if (opt == "--centring") {
      a.centring = number(opt, v);
      if (a.centring < 0.0) {
        usage_error("--centring: expected a weight >= 0, got '" + v + "'");
      }
    } else if (opt == "--flow-weight") {
      a.flow_weight = number(opt, v);
      if (a.flow_weight < 0.0) {
        usage_error("--flow-weight: expected a weight >= 0, got '" + v + "'");
      }
    } else if (opt == "--c1-weight" || opt == "--c2-weight") {
      const double w = number(opt, v);
      if (w < 0.0) {
        usage_error(opt + ": expected a weight >= 0, got '" + v + "'");
      }
      (opt == "--c1-weight" ? a.c1_weight : a.c2_weight) = w;
    } else if (opt == "--protrusion-inset" || opt == "--protrusion-margin") {
      const double x = number(opt, v);
      if (!(x >= 0.0 && x < 0.5)) {
        usage_error(opt + ": expected a fraction of the frame in [0, 0.5), got '" + v + "'");
      }
      (opt == "--protrusion-inset" ? a.protrusion_inset : a.protrusion_margin) = x;
    } else if (opt == "--centring-sigma") {
      a.centring_sigma = number(opt, v);
      if (!(a.centring_sigma > 0.0)) {
        usage_error("--centring-sigma: expected a positive number of steps, got '" + v + "'");
      }
    } else if (opt == "--perturb-deg") {
      a.perturb = number(opt, v);
    } else if (opt == "--clip-grad") {
      a.clip_grad = number(opt, v);
    } else if (opt == "--seed") {
      a.seed = static_cast<std::uint64_t>(number(opt, v));
    } else if (opt == "--out") {
      a.out = v;
    } else if (opt == "--log") {
      a.log = v;
    } else if (opt == "--plot") {
      a.plot = v;
    } else if (opt == "--checkpoint") {
      a.checkpoint = v;
    } else if (opt == "--checkpoint-every") {
      a.checkpoint_every = positive(opt, v);
    } else if (opt == "--resume") {
      a.resume = v;
    } else if (opt == "--max-updates") {
      a.max_updates = positive(opt, v);
    } else if (opt == "--evaluate") {
      a.evaluate = v;
    } else if (opt == "--soft-threshold") {
      a.soft_threshold = number(opt, v);
      if (*a.soft_threshold < 0.0 || *a.soft_threshold > 0.1) {
        usage_error("--soft-threshold: expected a number in [0, 0.1], got '" + v + "'");
      }
    } else if (opt == "--flow-cache") {
      a.flow_cache = v;
    } else {
      usage_error("unknown option " + opt);
    }
  }
  if (a.log.empty())
    a.log = a.out + ".csv";
  if (a.plot.empty())
    a.plot = a.out + ".png";
  if (a.checkpoint.empty())
    a.checkpoint = a.out + ".ckpt";
  if (a.paper.empty() && a.phone.empty() && a.gcsv.empty() && a.synthetic == 0) {
    usage_error("no training data: give --paper, --phone, --gcsv or --synthetic");
  }
  return a;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.5g", v);
  return b;
}

int run(int argc, char** argv) {
  const Args a = parse(argc, argv);
  const auto t_start = std::chrono::steady_clock::now();

  // Model shape: from the checkpoint when resuming, else from the options.
  engine::nn::NetworkConfig config = core::model::network_config_for_flow(a.flow_h, a.flow_w);
  config.lstm_hidden = a.lstm_hidden;
  config.fc_hidden = a.fc_hidden;
  config.code = a.code;
  core::training::TrainerOptions to;
  to.model.use_flow = !a.sensor_only;
  to.model.output.soft_threshold = a.soft_threshold.value_or(core::kReferenceSoftThreshold);
  std::uint64_t start_update = 0;
  std::optional<engine::io::WeightFile> resumed;
  if (!a.resume.empty()) {
    resumed = engine::io::load_weights(a.resume);
    config = engine::nn::NetworkConfig::from_map(resumed->header);
    to.model = core::model::model_options_from_header(resumed->header);
    if (a.soft_threshold) {
      to.model.output.soft_threshold = *a.soft_threshold;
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
  train_tool::FlowSettings fs;
  fs.w = config.in_w;
  fs.h = config.in_h;
  fs.cache_dir = a.flow_cache;
  // Decoding videos for flows costs minutes: only where something reads them.
  fs.from_video = use_flow || a.stages[2] > 0 || !a.evaluate.empty();
  fs.dis_width = a.flow_width;
  fs.preset = a.flow_preset;
  train_tool::FlowLoadStats flow_stats;
  fs.stats = &flow_stats;
  const auto settings_of = [&](const std::string& d) {
    train_tool::RecordingSettings s;
    if (auto it = a.calibration.find(d); it != a.calibration.end()) {
      s.hints.calibration = it->second;
    }
    s.hints.focal_px = a.focal_px;
    return s;
  };
  for (const auto& d : a.paper) {
    data.push_back(train_tool::load_paper_folder(d, fs, settings_of(d)));
  }
  for (const auto& d : a.phone) {
    data.push_back(train_tool::load_phone_capture(d, settings_of(d)));
  }
  for (std::size_t i = 0; i < a.gcsv.size(); ++i) {
    const std::string video =
        a.gcsv_video[i].empty() ? train_tool::video_beside_gcsv(a.gcsv[i]) : a.gcsv_video[i];
    if (!video.empty()) {
      data.push_back(train_tool::load_gcsv_video(a.gcsv[i], video, fs, settings_of(a.gcsv[i])));
    } else {
      data.push_back(train_tool::load_gcsv(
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
    std::vector<train_tool::EvalInput> inputs;
    for (std::size_t i = 0; i < data.size(); ++i) {
      train_tool::EvalInput in;
      in.sequence = &data[i];
      if (i < a.paper.size()) {
        const auto truth = std::filesystem::path(a.paper[i]) / "intended_per_frame.csv";
        if (std::filesystem::exists(truth)) {
          in.truth_csv = truth.string();
        }
      }
      inputs.push_back(in);
    }
    return train_tool::evaluate_model(a.evaluate, inputs, a.soft_threshold);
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
  to.perturb_deg = a.perturb;
  to.centring_weight = a.centring;
  to.centring_sigma_steps = a.centring_sigma;
  to.flow_weight = a.flow_weight;
  to.c1_weight = a.c1_weight;
  to.c2_weight = a.c2_weight;
  to.protrusion.inset = a.protrusion_inset;
  to.protrusion.margin = a.protrusion_margin;
  to.clip_grad_norm = a.clip_grad;
  to.seed = a.seed;
  const core::HistoryParams& hist = to.model.history;
  const auto sensor_clips = core::training::clip_starts(data, a.clip, hist, false, a.stride);
  const auto flow_clips = core::training::clip_starts(data, a.clip, hist, true, a.stride);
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
  std::vector<train_tool::Series> series(core::losses::kLossTerms + 1);
  series[0].name = "total";
  std::vector<train_tool::Marker> stage_markers;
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
    std::cout << " |g| " << fmt(st.grad_norm) << " " << fmt(sec) << " s\n" << std::flush;
    log << ',' << fmt(st.grad_norm) << ',' << fmt(sec) << '\n' << std::flush;
    if ((u + 1) % static_cast<std::uint64_t>(a.checkpoint_every) == 0) {
      save(a.checkpoint, u + 1);
      train_tool::write_loss_plot(a.plot, series, "dvs_train " + a.out, stage_markers);
    }
  }
  save(a.checkpoint, end);
  save(a.out, end);
  train_tool::write_loss_plot(a.plot, series, "dvs_train " + a.out, stage_markers);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::cout << "wrote " << a.out << " (" << std::filesystem::file_size(a.out) << " bytes), "
            << a.log << ", " << a.plot << " in " << fmt(wall) << " s\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "dvs_train: " << e.what() << "\n";
    return 1;
  }
}
