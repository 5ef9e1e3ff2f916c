#include "options.hpp"

#include <filesystem>
#include <sstream>

#include "dvs/core/model/rotation_flow.hpp"
#include "dvs/core/training/gyro_corruption.hpp"
#include "dvs/tools/cli.hpp"
#include "dvs/video/optical_flow.hpp"

namespace dvs::train_tool {
namespace {

using tools::UsageError;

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
  --focal PX           focal length (video pixels, 1..1e6) of --gcsv recordings whose log has
                       none (default: width / 1.27, with a warning)
  --gcsv FILE          a Gyroflow .gcsv with its video beside it (STEM.mp4/.mov/.mkv/.avi):
                       frames at the video's rate, flows computed from it; without a video,
                       frames at --gcsv-fps (default 30) and sensor-only
  --video FILE         the video of the --gcsv just before it (instead of the one beside it)
  --synthetic N        N built-in synthetic sequences with exact rotation flows (smoke runs)
In a --config file, paper, phone and gcsv take lists (paper = ["a", "b"]); --calibration and
--video pair with the data option just before them and so go on the command line only.

Model:
  --flow-size WxH      flow input of the network (default 120x68; the reference is 480x270)
  --sensor-only        no flow input (the stage-2 model: zero flow code)
  --flow-input KIND    raw (default): the measured flow; residual: the measured flow minus the
                       flow the measured (possibly --gyro-corrupt-ed) rotation predicts between
                       the two frames (rows at their own times); stored as model.flow_input, and
                       dvs_run computes the same from its gyro
  --gaussian-base S,L  the network's step applies to an online Gaussian smoother's pose
                       (sigma S ms, look-ahead L ms; dvs_run's --predictor gaussian with
                       --gaussian-sigma-ms S --gaussian-lookahead-ms L) instead of to the
                       previous virtual pose: it learns a correction to that smoother; the
                       model's look-ahead is the larger of L and --future-real's (stored as
                       model.base_sigma_ns / model.base_lookahead_ns)
  --lstm-hidden A,B    LSTM sizes (default 512,512)   --fc-hidden N (default 256)
  --code N             flow code width (default 64)
  --past-real N        real poses before the frame in the input, 2..100 (10, the reference's)
  --future-real N      real poses after it, 9..100 (10): the look-ahead is N x 40 ms, and
                       the latency on a live device (the reference's 400 ms; 25 = 1 s)

Training:
  --stages A,B,C       updates in stages 1, 2, 3 (default 300,150,0), not all 0; stage 3 needs
                       flows
  --batch N (16, 1..4096)  --clip N (50, 2..100000)  --threads N (2, 1..1024)
  --lr X (1e-4, in (0, 1], halved half-way)  --wd X (1e-4, Adam L2, 0..1)
  --adamw              decoupled weight decay (AdamW: w -= lr * wd * w after the Adam step)
                       instead of the reference's L2 term in the gradient: Adam divides that
                       term by the weight's own gradient scale, so where gradients are small
                       (the flow encoder's) it dominates and each step moves the weight about
                       lr toward zero
  --perturb-deg X (6, 0..90)  --seed N (1)
  --clip-grad X        (alias --clip-grad-norm) clip the global L2 norm of the gradient over all
                       parameters to X before each Adam step (0 = off, the default); the
                       console line of an update that was clipped ends in "clipped", and the
                       run's end says how many were
  --gyro-corrupt SPEC  gyro-corruption augmentation (off by default): the network sees, and its
                       virtual poses follow, what a corrupted gyro would measure, while the
                       losses judge what the viewer sees of the true motion (the warp uses the
                       measured pose: E = V ⊗ M* ⊗ T). SPEC is KEY=VALUE,...: noise=X (white
                       noise, deg/s per sample per axis), bias=X (initial bias σ, deg/s per axis),
                       walk=X (bias random walk, deg/s per √s), offset=MS (gyro clock offset,
                       uniform in ±MS ms), seed=N (1), prob=P (share of clips that see it, drawn
                       per clip and update; 1). One draw per training sequence, keyed by its
                       index and the seed
  --centring X         weight of the centring loss (pull toward the Gaussian-weighted mean of
                       the real poses in the window) added in stages 2 and 3 (0: the reference,
                       which is blind there to a constant offset from the real camera)
  --centring-sigma S   its Gaussian sigma in steps (2.5)
  --flow-weight X      weight of the optical-flow loss in stage 3 (0.1, the reference's)
  --c1-weight X        weight of the C1 smoothness loss in every stage (10, the reference's)
  --c2-weight X        weight of the C2 smoothness loss in every stage (200, the reference's)
  --protrusion-inset X  the protrusion loss's corners sit at X and 1 - X of the frame (0.08;
                       0..0.49)
  --protrusion-margin X  and must stay in [X, 1 - X] after the warp (0.04; 0..0.49): the
                       reference's pair allows about 4 % of the frame; a crop of zoom Z allows
                       0.5 - 0.5/Z
  --stride N           clip start stride in frames (default 5)

Output:
  --out FILE           final weights (default dvs_weights.dvsw); its folder, and those of --log,
                       --plot and --checkpoint, must exist (checked before any work)
  --log FILE           CSV log, one row per update (default <out>.csv)
  --plot FILE          PNG of the loss curves (default <out>.png)
  --checkpoint FILE    checkpoint path (default <out>.ckpt); written every --checkpoint-every
                       N updates (default 50) and at the end
  -y, --overwrite      replace outputs that exist (default: refuse, exit status 2; a run resumed
                       from its own --checkpoint continues its outputs)   -n  never replace one
                       No output may be a training input or another output; each is written
                       under a temporary name and renamed when whole (the log at checkpoints)
  --max-updates N      stop after N updates in this run (checkpointed; --resume continues)
  --resume FILE        continue from a checkpoint: its weights, Adam moments (FILE.adam) and
                       schedule: --stages, --batch, --clip, --seed, --lr, --wd, --adamw,
                       --centring, --centring-sigma, --flow-weight, --c1-weight, --c2-weight, the
                       protrusion pair, --clip-grad and --gyro-corrupt come from the checkpoint
                       (one given with another value is refused)
  --flow-cache DIR     cache of shrunk flows (default .dvs_flow_cache); video flows are keyed by
                       the video's stamp, --flow-size, --flow-preset, --flow-width and the OIS;
                       each file carries a checksum: a damaged or non-finite one is recomputed
  --flow-preset P      DIS preset for flows from videos: ultrafast, fast, medium (default
                       ultrafast, as dvs_run)
  --flow-width N       DIS working width for flows from videos, 32..4096 (default 480, as
                       dvs_run)
  --evaluate FILE       no training: path quality of weights FILE on the data (truth from a
                       paper folder's intended_per_frame.csv, as dvs_synth writes)
  --soft-threshold X   inference soft threshold in [0, 0.1]: stored in the trained weights for
                       dvs_run (default 0.0006, the reference's); with --evaluate it overrides
                       the file's
)";

std::vector<int> int_list(const std::string& opt, const std::string& text, long long lo,
                          long long hi);

}  // namespace

core::model::ModelOptions::GaussianBase parse_gaussian_base(const std::string& text) {
  const std::vector<int> ms = int_list("--gaussian-base", text, 0, 10'000);
  if (ms.size() != 2) {
    throw UsageError("--gaussian-base: expected SIGMA_MS,LOOKAHEAD_MS, got '" + text + "'");
  }
  core::model::ModelOptions::GaussianBase b;
  b.sigma_ns = static_cast<core::TimeNs>(ms[0]) * 1'000'000;
  b.lookahead_ns = static_cast<core::TimeNs>(ms[1]) * 1'000'000;
  try {
    core::model::validate_base(b);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--gaussian-base: ") + e.what());
  }
  return b;
}

namespace {

std::vector<int> int_list(const std::string& opt, const std::string& text, long long lo,
                          long long hi) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string part;
  const CLI::Validator whole = tools::integer_in(lo, hi);
  while (std::getline(ss, part, ',')) {
    if (!whole(part).empty()) {
      throw UsageError(opt + ": expected a comma-separated list of whole numbers in [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + text + "'");
    }
    out.push_back(std::stoi(part));
  }
  if (out.empty()) {
    throw UsageError(opt + ": expected a comma-separated list, got '" + text + "'");
  }
  return out;
}

// An output's folder must exist before hours of training, not after.
void check_output_folder(const std::string& opt, const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  if (!fs::is_directory(dir)) {
    throw UsageError(opt + " " + path + ": no such folder " + dir.string());
  }
  if (fs::is_directory(p)) {
    throw UsageError(opt + " " + path + ": is a folder");
  }
}

}  // namespace

std::optional<int> parse_args(int argc, char** argv, Args& a) {
  using tools::add_number;
  CLI::App app;
  tools::configure(app, "dvs_train", kHelp);
  // The data options in command-line order: --calibration and --video pair with the one before.
  const auto list = [&](const std::string& name, std::vector<std::string>& values) {
    return app.add_option(name, values)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->expected(1)
        ->allow_extra_args(false);
  };
  std::vector<std::string> paper, phone, gcsv, calibration, video;
  CLI::Option* paper_opt = list("--paper", paper);
  CLI::Option* phone_opt = list("--phone", phone);
  CLI::Option* gcsv_opt = list("--gcsv", gcsv);
  CLI::Option* calibration_opt = list("--calibration", calibration);
  CLI::Option* video_opt = list("--video", video);
  add_number(app, "--focal", a.focal_px, 1, 1e6);
  add_number(app, "--gcsv-fps", a.gcsv_fps, 1, 1000);
  add_number(app, "--synthetic", a.synthetic, 1, 10000);
  std::string flow_size, lstm_hidden, stages;
  app.add_option("--flow-size", flow_size);
  app.add_flag("--sensor-only", a.sensor_only);
  app.add_option("--flow-input", a.flow_input);
  app.add_option("--lstm-hidden", lstm_hidden);
  app.add_option("--gaussian-base", a.gaussian_base);
  add_number(app, "--fc-hidden", a.fc_hidden, 1, 8192);
  add_number(app, "--code", a.code, 1, 8192);
  add_number(app, "--past-real", a.past_real, 2, 100);
  add_number(app, "--future-real", a.future_real, 9, 100);
  app.add_option("--stages", stages);
  add_number(app, "--batch", a.plan.batch, 1, 4096);
  add_number(app, "--clip", a.plan.clip, 2, 100000);
  add_number(app, "--threads", a.plan.threads, 1, 1024);
  add_number(app, "--stride", a.plan.stride, 1, 1000000);
  add_number(app, "--lr", a.plan.lr, 1e-12, 1);
  add_number(app, "--wd", a.plan.wd, 0, 1);
  app.add_flag("--adamw", a.plan.adamw);
  add_number(app, "--centring", a.plan.centring, 0, 1e6);
  add_number(app, "--centring-sigma", a.plan.centring_sigma, 0.01, 1e4);
  add_number(app, "--flow-weight", a.plan.flow_weight, 0, 1e6);
  add_number(app, "--c1-weight", a.plan.c1_weight, 0, 1e6);
  add_number(app, "--c2-weight", a.plan.c2_weight, 0, 1e6);
  add_number(app, "--protrusion-inset", a.plan.protrusion_inset, 0, 0.49);
  add_number(app, "--protrusion-margin", a.plan.protrusion_margin, 0, 0.49);
  add_number(app, "--perturb-deg", a.plan.perturb_deg, 0, 90);
  add_number(app, "--clip-grad,--clip-grad-norm", a.plan.clip_grad, 0, 1e9);
  app.add_option("--gyro-corrupt", a.plan.gyro_corrupt);
  add_number(app, "--seed", a.plan.seed, 0, 1e18);
  app.add_option("--out", a.out);
  app.add_option("--log", a.log);
  app.add_option("--plot", a.plot);
  app.add_option("--checkpoint", a.checkpoint);
  add_number(app, "--checkpoint-every", a.checkpoint_every, 1, 1e9);
  app.add_option("--resume", a.resume);
  add_number(app, "--max-updates", a.max_updates, 1, 1e12);
  app.add_option("--evaluate", a.evaluate);
  add_number(app, "--soft-threshold", a.soft_threshold, 0, 0.1);
  app.add_option("--flow-cache", a.flow_cache);
  app.add_option("--flow-preset", a.flow_preset);
  add_number(app, "--flow-width", a.flow_width, 32, 4096);
  tools::OverwriteFlags overwrite;
  tools::add_overwrite_flags(app, overwrite);
  return tools::parse(app, argc, argv, [&] {
    a.overwrite = overwrite.policy();
    a.config_files = tools::config_files(app);
    for (const CLI::Option* o : app.get_options()) {
      if (o->count() > 0) {
        a.given.insert(o->get_name());
      }
    }
    // Walk the command line in order; what a config file gave (lists) comes after it.
    std::map<const CLI::Option*, std::size_t> used;
    const auto take_data = [&](const CLI::Option* o, const std::string& v) {
      if (o == paper_opt) {
        a.paper.push_back(v);
      } else if (o == phone_opt) {
        a.phone.push_back(v);
      } else {
        a.gcsv.push_back(v);
        a.gcsv_video.emplace_back();
      }
      a.last_data = v;
    };
    for (const CLI::Option* o : app.parse_order()) {
      const std::size_t i = used[o]++;
      if (i >= o->results().size()) {
        continue;
      }
      const std::string& v = o->results()[i];
      if (o == paper_opt || o == phone_opt || o == gcsv_opt) {
        take_data(o, v);
      } else if (o == calibration_opt) {
        if (a.last_data.empty() || a.calibration.count(a.last_data)) {
          throw UsageError("--calibration " + v +
                           ": pairs with the --paper, --phone or --gcsv just before it, and there "
                           "is none without one");
        }
        if (!std::filesystem::is_regular_file(v)) {
          throw UsageError("--calibration " + v + ": no such file");
        }
        a.calibration[a.last_data] = v;
      } else if (o == video_opt) {
        if (a.gcsv.empty() || !a.gcsv_video.back().empty()) {
          throw UsageError("--video " + v +
                           ": pairs with the --gcsv just before it, and there is none without a "
                           "video");
        }
        if (!std::filesystem::is_regular_file(v)) {
          throw UsageError("--video " + v + ": no such file");
        }
        a.gcsv_video.back() = v;
      }
    }
    for (const CLI::Option* o : {paper_opt, phone_opt, gcsv_opt, calibration_opt, video_opt}) {
      for (std::size_t i = used[o]; i < o->results().size(); ++i) {
        if (o == calibration_opt || o == video_opt) {
          throw UsageError(o->get_name() +
                           " pairs with the data option before it on the command line; a "
                           "--config file cannot give it");
        }
        take_data(o, o->results()[i]);
      }
    }
    if (!flow_size.empty()) {
      const auto x = flow_size.find('x');
      std::string w = x == std::string::npos ? "" : flow_size.substr(0, x);
      std::string h = x == std::string::npos ? "" : flow_size.substr(x + 1);
      const CLI::Validator side = tools::integer_in(8, 1920);
      if (x == std::string::npos || !side(w).empty() || !side(h).empty()) {
        throw UsageError("--flow-size: expected WxH, each 8..1920, got '" + flow_size + "'");
      }
      a.flow_w = std::stoi(w);
      a.flow_h = std::stoi(h);
    }
    if (!lstm_hidden.empty()) {
      a.lstm_hidden = int_list("--lstm-hidden", lstm_hidden, 1, 8192);
    }
    if (!stages.empty()) {
      const std::vector<int> counts = int_list("--stages", stages, 0, 100'000'000);
      if (counts.size() != 3) {
        throw UsageError("--stages: expected three counts A,B,C, got '" + stages + "'");
      }
      a.plan.stages = {counts[0], counts[1], counts[2]};
    }
    if (a.evaluate.empty() && a.resume.empty() && a.plan.total() == 0) {
      throw UsageError("--stages " + stages +
                       ": no update in any stage would write untrained weights");
    }
    try {
      core::model::flow_input_kind_from_string(a.flow_input);
    } catch (const std::exception& e) {
      throw UsageError(std::string("--flow-input: ") + e.what());
    }
    if (!a.gaussian_base.empty()) {
      parse_gaussian_base(a.gaussian_base);  // throws UsageError
    }
    try {
      core::training::parse_gyro_corruption(a.plan.gyro_corrupt);
    } catch (const std::exception& e) {
      throw UsageError(std::string("--gyro-corrupt: ") + e.what());
    }
    try {
      video::parse_flow_preset(a.flow_preset);
    } catch (const std::exception& e) {
      throw UsageError(std::string("--flow-preset: ") + e.what());
    }
    if (a.log.empty()) {
      a.log = a.out + ".csv";
    }
    if (a.plot.empty()) {
      a.plot = a.out + ".png";
    }
    if (a.checkpoint.empty()) {
      a.checkpoint = a.out + ".ckpt";
    }
    if (a.evaluate.empty()) {
      check_output_folder("--out", a.out);
      check_output_folder("--log", a.log);
      check_output_folder("--plot", a.plot);
      check_output_folder("--checkpoint", a.checkpoint);
    }
    if (!a.resume.empty() && !std::filesystem::is_regular_file(a.resume)) {
      throw UsageError("--resume " + a.resume + ": no such file");
    }
    if (a.paper.empty() && a.phone.empty() && a.gcsv.empty() && a.synthetic == 0) {
      throw UsageError("no training data: give --paper, --phone, --gcsv or --synthetic");
    }
  });
}

}  // namespace dvs::train_tool
