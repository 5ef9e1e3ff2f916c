// dvs_path_sweep: the path-level half of the real-motion evaluation (issue 13). Loads rendered
// recordings (dvs_synth's paper-layout folders), tunes the causal EIS on the train split, runs
// every method on the val split over a sweep of zooms with dvs_run's crop limit, and writes
// jitter-against-kept-FOV tables and plots. Paths only: no rendering, no feature matching, so
// the scores have no measurement noise (the image half lives in real_motion_eval.sh).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "curve_plot.hpp"
#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/core/training/gyro_corruption.hpp"
#include "dvs/tools/cli.hpp"
#include "dvs/video/training/training_data.hpp"
#include "fov_curve.hpp"
#include "split_check.hpp"
#include "sweep_methods.hpp"

namespace fs = std::filesystem;
using namespace dvs;
using bench_rm::Clip;
using bench_rm::MethodSpec;
using bench_rm::Score;

namespace {

std::vector<double> number_list(const std::string& s, const std::string& what, double lo,
                                double hi) {
  std::vector<double> out;
  std::stringstream in(s);
  std::string part;
  while (std::getline(in, part, ',')) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != part.size() || !std::isfinite(v) || v < lo || v > hi) {
      throw CLI::ValidationError(what, "'" + part + "' is not a number in [" + std::to_string(lo) +
                                           ", " + std::to_string(hi) + "]");
    }
    out.push_back(v);
  }
  if (out.empty()) {
    throw CLI::ValidationError(what, "empty list");
  }
  return out;
}

// Frames are scored where every method has its whole pose window (`window`: the widest history
// and look-ahead among the methods), so that all of them see the same frames.
Clip load_clip(const std::string& spec, const video::training::FlowSettings& flow,
               const core::HistoryParams& window,
               const core::training::GyroCorruption& corruption) {
  const std::size_t a = spec.find(':'), b = spec.find(':', a + 1);
  if (a == std::string::npos || b == std::string::npos) {
    throw std::invalid_argument("--clip '" + spec + "': expected SPLIT:KIND:FOLDER");
  }
  Clip c;
  c.split = spec.substr(0, a);
  c.kind = spec.substr(a + 1, b - a - 1);
  c.folder = spec.substr(b + 1);
  if (c.split != "train" && c.split != "val") {
    throw std::invalid_argument("--clip '" + spec + "': split must be train or val");
  }
  if (c.kind != "real" && c.kind != "synthetic" && c.kind != "parallax") {
    throw std::invalid_argument("--clip '" + spec + "': kind must be real, synthetic or parallax");
  }
  c.name = fs::path(c.folder).filename().string();
  c.seq = video::training::load_paper_folder(c.folder, flow);
  core::OrientationTrack truth_track;
  if (corruption.enabled()) {  // methods see the measured gyro; the score sees the truth too
    truth_track = c.seq.real;
    core::training::CorruptionDraw draw;
    c.seq.real = core::training::corrupted_track(truth_track, corruption,
                                                 core::training::stream_of(c.name), &draw);
    std::fprintf(stderr, "\n%s: gyro offset %.2f ms, initial bias %.3f %.3f %.3f deg/s\n",
                 c.name.c_str(), draw.offset_ns * 1e-6, draw.initial_bias_dps.x(),
                 draw.initial_bias_dps.y(), draw.initial_bias_dps.z());
  }
  const core::losses::LossCamera& k = c.seq.camera;
  c.camera = {k.fx, k.fy, k.cx, k.cy, static_cast<int>(k.width), static_cast<int>(k.height)};
  const core::HistoryParams& h = window;
  for (std::size_t f = 0; f < c.seq.frame_times.size(); ++f) {
    const core::TimeNs t = c.seq.frame_times[f];
    if (t - (h.past_real + 1) * h.step_ns >= c.seq.real.front_time() &&
        t + h.future_real * h.step_ns <= c.seq.real.back_time()) {
      c.times.push_back(t);
      c.frame_index.push_back(static_cast<int>(f));
      c.real.push_back(c.seq.real.at(t).q);
      if (!truth_track.empty()) {
        c.true_real.push_back(truth_track.at(t).q);
      }
    }
  }
  if (c.times.size() < 60) {
    throw std::runtime_error(c.folder + ": fewer than 60 frames with a whole pose window");
  }
  const fs::path truth = fs::path(c.folder) / "intended_per_frame.csv";
  if (fs::exists(truth)) {
    const core::smoothing::PosePath p = core::smoothing::read_pose_csv(truth.string());
    std::vector<core::Quat> q;
    for (const core::TimeNs t : c.times) {
      q.push_back(p.at(t));
    }
    c.truth = std::move(q);
  }
  return c;
}

struct Row {
  const Clip* clip;
  std::string method;
  Score s;
};

void write_rows(const fs::path& path, const std::vector<Row>& rows) {
  std::ofstream out(path);
  out << "split,kind,clip,method,zoom,frames,hf_deg,hf_roll_deg,hf_px,hf_max_px,fov_kept,"
         "crop_max,crop_p99,max_dev_deg,at_limit,residual_deg\n";
  for (const Row& r : rows) {
    const Score& s = r.s;
    char buf[512];
    std::snprintf(
        buf, sizeof buf, "%s,%s,%s,%s,%.3f,%ld,%.5f,%.5f,%.4f,%.4f,%.5f,%.5f,%.5f,%.4f,%.4f,%.5f\n",
        r.clip->split.c_str(), r.clip->kind.c_str(), r.clip->name.c_str(), r.method.c_str(), s.zoom,
        s.jitter.frames, s.jitter.rms_deg, s.jitter.roll_rms_deg, s.jitter.rms_px, s.jitter.max_px,
        s.crop.fov_kept, s.crop.max_zoom, s.crop.p99_zoom, s.crop.max_deviation_deg, s.at_limit,
        s.residual_deg);
    out << buf;
  }
  if (!out) {
    throw std::runtime_error(path.string() + ": cannot write");
  }
}

// Mean over the clips of one (split, kind) for each (method, zoom). Jitter is averaged
// geometrically, so that every clip counts the same whatever its amount of motion (one waving
// take would otherwise outweigh every steady one).
struct Mean {
  double hf_px = 0, hf_deg = 0, fov = 0, at_limit = 0, residual = 0;
  int n = 0;
};
// One clip's score as a curve point (a mean over one clip).
Mean single(const Score& s) {
  return {s.jitter.rms_px, s.jitter.rms_deg, s.crop.fov_kept, s.at_limit, s.residual_deg, 1};
}
using MeanTable = std::map<std::string, std::map<double, Mean>>;  // method -> zoom -> mean

MeanTable means(const std::vector<Row>& rows, const std::string& split, const std::string& kind) {
  MeanTable t;
  for (const Row& r : rows) {
    if (r.clip->split != split || (kind != "*" && r.clip->kind != kind)) {
      continue;
    }
    Mean& m = t[r.method][r.s.zoom];
    m.hf_px += std::log(std::max(1e-12, r.s.jitter.rms_px));
    m.hf_deg += std::log(std::max(1e-12, r.s.jitter.rms_deg));
    m.fov += r.s.crop.fov_kept;
    m.at_limit += r.s.at_limit;
    m.residual += r.s.residual_deg;
    ++m.n;
  }
  for (auto& [method, zooms] : t) {
    for (auto& [z, m] : zooms) {
      m.hf_px = std::exp(m.hf_px / m.n);
      m.hf_deg = std::exp(m.hf_deg / m.n);
      m.fov /= m.n;
      m.at_limit /= m.n;
      m.residual /= m.n;
    }
  }
  return t;
}

// The method's mean jitter at a kept FOV, interpolated along its zoom curve (fov_curve.hpp).
double jitter_at_fov(const std::map<double, Mean>& curve, double fov) {
  std::vector<std::pair<double, double>> pts;
  for (const auto& [z, m] : curve) {
    pts.emplace_back(m.fov, m.hf_px);
  }
  return bench_rm::value_at_fov(std::move(pts), fov);
}

// Geometric mean over the clips of (split, kind) of each clip's jitter at the kept FOV, each
// interpolated along that clip's own zoom curve: every clip is compared at the FOV asked for.
// NaN when some clip cannot keep that FOV.
double clip_mean_at_fov(const std::vector<Row>& rows, const std::string& split,
                        const std::string& kind, const std::string& method, double fov) {
  std::map<std::string, std::map<double, Mean>> curves;
  for (const Row& r : rows) {
    if (r.clip->split == split && r.clip->kind == kind && r.method == method) {
      curves[r.clip->name][r.s.zoom] = single(r.s);
    }
  }
  double acc = 0.0;
  int n = 0;
  for (const auto& [clip, curve] : curves) {
    const double j = jitter_at_fov(curve, fov);
    if (!std::isfinite(j)) {
      return std::nan("");
    }
    acc += std::log(std::max(1e-12, j));
    ++n;
  }
  return n > 0 ? std::exp(acc / n) : std::nan("");
}

// Scores each setting on the train split's real-motion clips at every zoom (rows into *tuning)
// and returns the one with the least jitter at the target kept FOV, with that jitter.
std::pair<std::string, double> tune(const std::vector<std::string>& specs,
                                    const std::vector<Clip>& clips,
                                    const std::vector<double>& zooms, double target_fov,
                                    const char* what, std::vector<Row>* tuning) {
  std::vector<Row> rows;
  for (const std::string& spec : specs) {
    const MethodSpec m = bench_rm::parse_method(spec);
    for (const Clip& c : clips) {
      if (c.split == "train" && c.kind == "real") {
        const std::vector<core::Quat> path = bench_rm::run_method(m, c);
        for (const double z : zooms) {
          rows.push_back({&c, spec, bench_rm::score_path(path, c, z)});
        }
      }
    }
    std::fprintf(stderr, "\rtuning the %s: %s   ", what, spec.c_str());
  }
  std::fprintf(stderr, "\n");
  if (rows.empty()) {
    throw std::invalid_argument(std::string("no train:real clip to tune the ") + what + " on");
  }
  std::string best;
  double best_px = 1e300;
  for (const std::string& spec : specs) {
    const double j = clip_mean_at_fov(rows, "train", "real", spec, target_fov);
    if (std::isfinite(j) && j < best_px) {
      best_px = j;
      best = spec;
    }
  }
  if (best.empty()) {
    throw std::runtime_error(std::string("no ") + what +
                             " setting keeps the target FOV on the train split");
  }
  tuning->insert(tuning->end(), rows.begin(), rows.end());
  return {best, best_px};
}

cv::Scalar color_for(std::size_t i) {
  static const cv::Scalar palette[] = {
      {40, 40, 200},   {200, 120, 0},   {40, 160, 40},  {160, 40, 160}, {0, 140, 220},
      {120, 120, 120}, {200, 200, 0},   {20, 20, 20},   {90, 60, 240},  {0, 90, 140},
      {140, 200, 90},  {230, 130, 200}, {60, 200, 230}, {110, 30, 30}};
  return palette[i % 14];
}

}  // namespace

constexpr const char* kHelp =
    R"(usage: dvs_path_sweep --clip SPLIT:KIND:FOLDER ... [--method M ...] -o OUT

Path-level comparison of stabilizers at equal crop on rendered recordings (dvs_synth's folders).
Tunes the causal EIS and an online Gaussian (the model's look-ahead) on the train split's
real-motion clips (least jitter at --target-fov), then
runs every method on the val split at each zoom with dvs_run's crop limit and writes
OUT/sweep.csv, OUT/tuning.csv, OUT/summary.md and OUT/jitter_vs_fov_<kind>.png. Jitter: the
high-frequency residual of the virtual camera's frame-to-frame rotation (0.25 s Gaussian
low-pass removed), in input pixels; kept FOV: 1 / the crop the path needs.

  --clip SPLIT:KIND:FOLDER  split train | val, kind real | synthetic | parallax (repeatable);
                        FOLDER a dvs_synth clip: a recording (its gyro log, or its profile
                        and seed, from synth.json) in both splits is refused
  --method M            none | eis:TAU:LOOKAHEAD | gaussian:SIGMA[:LOOKAHEAD] (seconds; no
                        look-ahead: offline) |
                        learned:LABEL:FILE[:full|sensor|zeroflow[:st=X,warmup=N]] (a soft
                        threshold instead of the file's; N warm-up steps) (repeatable; the tuned EIS
                        and online Gaussian are always added)
  --eis-taus LIST       EIS time constants to tune over, s (0.1,0.2,0.3,0.4,0.6,0.8,1.2,1.6)
  --eis-lookaheads LIST EIS look-aheads to tune over, s, <= 2 (0,0.1,0.2,0.3,0.4: up to the
                        default model's; give up to a longer model's own for a fair match)
  --gauss-sigmas LIST   sigmas of the online Gaussian to tune over, s
                        (0.1,0.15,0.2,0.3,0.4,0.5,0.7,1)
  --gauss-lookaheads LIST  its look-aheads, s, <= 2 (0.4: the model's); one tuned method
                        gaussian-online-tuned(SIGMA:LOOKAHEAD) each
  --zooms LIST          zooms of the sweep (1.01,1.02,1.03,1.05,1.075,1.1,1.15,1.2,1.3,1.4,1.5)
  --target-fov F        kept FOV at which methods are compared and the EIS tuned (0.87)
  --flow-cache DIR      folder of the flow caches (dvs_train's format)
  --gyro-corrupt SPEC   every clip's gyro corrupted as dvs_train --gyro-corrupt does (noise=,
                        bias=, walk=, offset=, seed=; one draw per clip, keyed by its folder
                        name): the methods (and the tuning) see the measured gyro, and each path
                        is scored as the camera the viewer sees, V ⊗ M* ⊗ T, against the true
                        motion
  -o, --out DIR         output folder (created)
)";

int main(int argc, char** argv) {
  CLI::App app;
  dvs::tools::configure(app, "dvs_path_sweep", kHelp);
  std::vector<std::string> clip_specs, method_specs;
  std::string out_dir, flow_cache,
      taus = "0.1,0.2,0.3,0.4,0.6,0.8,1.2,1.6", lookaheads = "0,0.1,0.2,0.3,0.4",
      sigmas = "0.1,0.15,0.2,0.3,0.4,0.5,0.7,1",
      zooms_text = "1.01,1.02,1.03,1.05,1.075,1.1,1.15,1.2,1.3,1.4,1.5";
  double target_fov = 0.87;
  std::string gauss_lookaheads = "0.4";
  app.add_option("--clip", clip_specs,
                 "SPLIT:KIND:FOLDER, split train|val, kind real|synthetic|parallax")
      ->required();
  app.add_option(
      "--method", method_specs,
      "none | eis:TAU:LOOKAHEAD | gaussian:SIGMA | learned:LABEL:FILE[:full|sensor|zeroflow] "
      "(seconds); the tuned EIS is added as eis-tuned");
  app.add_option("--eis-taus", taus, "EIS time constants to tune over (s)");
  app.add_option("--eis-lookaheads", lookaheads, "EIS look-aheads to tune over (s, <= 2)");
  app.add_option("--gauss-sigmas", sigmas, "online Gaussian sigmas to tune over (s)");
  app.add_option("--gauss-lookaheads", gauss_lookaheads,
                 "its look-aheads, one tuned method each (s, <= 2)");
  app.add_option("--zooms", zooms_text, "zooms of the sweep");
  app.add_option("--target-fov", target_fov,
                 "kept FOV at which methods are compared and the EIS is tuned")
      ->check(dvs::tools::number_in(0.5, 1.0));
  app.add_option("--flow-cache", flow_cache, "folder for the flow caches (dvs_train's format)");
  std::string gyro_corrupt;
  app.add_option("--gyro-corrupt", gyro_corrupt,
                 "corrupt every clip's gyro (dvs_train's spec); score what the viewer sees");
  app.add_option("-o,--out", out_dir, "output folder (created)")->required();
  if (const auto status = dvs::tools::parse(app, argc, argv)) {
    return *status;
  }
  try {
    const std::vector<double> zooms = number_list(zooms_text, "--zooms", 1.0, 2.0);
    const std::vector<double> tau_list = number_list(taus, "--eis-taus", 0.01, 10.0);
    const std::vector<double> la_list = number_list(lookaheads, "--eis-lookaheads", 0.0, 2.0);
    const std::vector<double> sigma_list = number_list(sigmas, "--gauss-sigmas", 0.01, 3.0);
    std::vector<MethodSpec> methods;
    for (const std::string& m : method_specs) {
      methods.push_back(bench_rm::parse_method(m));
    }
    const core::training::GyroCorruption corruption =
        core::training::parse_gyro_corruption(gyro_corrupt);
    fs::create_directories(out_dir);
    video::training::FlowSettings flow;
    flow.cache_dir = flow_cache;
    flow.verbose = false;
    core::HistoryParams window;
    for (const MethodSpec& m : methods) {
      if (m.kind == MethodSpec::Kind::kLearned) {
        const core::model::OnlineModel model = core::model::OnlineModel::load(m.weights);
        const core::HistoryParams& h = model.options().history;
        window.past_real = std::max(window.past_real, h.past_real);
        window.future_real = std::max(window.future_real, h.future_real);
        if (model.options().use_flow && m.flow_mode == "full") {
          flow.w = model.network().config().in_w;
          flow.h = model.network().config().in_h;
        }
      }
    }
    // A val clip made from a train recording would score tuning data as held out: refused
    // before anything is loaded.
    std::vector<bench_rm::SplitClip> split;
    for (const std::string& spec : clip_specs) {
      const std::size_t a = spec.find(':'), b = spec.find(':', a + 1);
      if (a != std::string::npos && b != std::string::npos) {  // else load_clip says what is wrong
        split.push_back({spec.substr(0, a), spec.substr(b + 1)});
      }
    }
    bench_rm::check_split(split);
    std::vector<Clip> clips;
    for (const std::string& spec : clip_specs) {
      video::training::FlowSettings f = flow;
      if (spec.rfind("train:", 0) == 0) {
        f.w = f.h = 0;  // the train split only tunes the EIS: no flow needed
      }
      std::fprintf(stderr, "\rloading %zu/%zu: %s            ", clips.size() + 1, clip_specs.size(),
                   spec.c_str());
      clips.push_back(load_clip(spec, f, window, corruption));
    }
    std::fprintf(stderr, "\n");

    // 1. Tune the EIS, and the online Gaussian at the model's look-ahead, on the train split's
    // real-motion clips: least jitter at the target kept FOV.
    std::vector<Row> tuning;
    std::vector<std::string> eis_specs;
    for (const double tau : tau_list) {
      for (const double la : la_list) {
        char spec[64];
        std::snprintf(spec, sizeof spec, "eis:%g:%g", tau, la);
        eis_specs.emplace_back(spec);
      }
    }
    const auto [best, best_px] = tune(eis_specs, clips, zooms, target_fov, "EIS", &tuning);
    // One online Gaussian per look-ahead, each tuned over the sigmas.
    std::vector<MethodSpec> gauss_tuned;
    std::string gauss_line;
    for (const double la : number_list(gauss_lookaheads, "--gauss-lookaheads", 0.0, 2.0)) {
      std::vector<std::string> specs;
      for (const double sigma : sigma_list) {
        char spec[64];
        std::snprintf(spec, sizeof spec, "gaussian:%g:%g", sigma, la);
        specs.emplace_back(spec);
      }
      const auto [g, g_px] = tune(specs, clips, zooms, target_fov, "online Gaussian", &tuning);
      gauss_tuned.push_back(bench_rm::parse_method(g));
      gauss_tuned.back().label = "gaussian-online-tuned(" + g.substr(9) + ")";
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s%s (%.4f px)", gauss_line.empty() ? "" : ", ", g.c_str(),
                    g_px);
      gauss_line += buf;
    }
    write_rows(fs::path(out_dir) / "tuning.csv", tuning);
    MethodSpec eis_tuned = bench_rm::parse_method(best);
    eis_tuned.label = "eis-tuned(" + best.substr(4) + ")";
    methods.insert(methods.begin(), gauss_tuned.begin(), gauss_tuned.end());
    methods.insert(methods.begin(), eis_tuned);
    std::fprintf(stderr, "tuned on the train split at kept FOV %.3f: %s (%.4f px), %s\n",
                 target_fov, best.c_str(), best_px, gauss_line.c_str());

    // 2. Every method on the val split, every zoom.
    std::vector<Row> rows;
    std::size_t done = 0;
    for (const Clip& c : clips) {
      if (c.split != "val") {
        continue;
      }
      for (const MethodSpec& m : methods) {
        const std::vector<core::Quat> path = bench_rm::run_method(m, c);
        for (const double z : zooms) {
          rows.push_back({&c, m.label, bench_rm::score_path(path, c, z)});
        }
        std::fprintf(stderr, "\rval: %zu paths", ++done);
      }
    }
    std::fprintf(stderr, "\n");
    write_rows(fs::path(out_dir) / "sweep.csv", rows);

    // 2b. The EIS oracle: on each val clip, the best setting of the grid at the target FOV, chosen
    // on that clip itself. No tuning can beat it, so it bounds what any EIS setting could claim.
    std::map<std::string, double> oracle;  // clip name -> jitter
    std::map<std::string, std::string> oracle_setting;
    for (const Clip& c : clips) {
      if (c.split != "val") {
        continue;
      }
      double best_clip = 1e300;
      for (const double tau : tau_list) {
        for (const double la : la_list) {
          char spec[64];
          std::snprintf(spec, sizeof spec, "eis:%g:%g", tau, la);
          const std::vector<core::Quat> path =
              bench_rm::run_method(bench_rm::parse_method(spec), c);
          std::map<double, Mean> curve;
          for (const double z : zooms) {
            curve[z] = single(bench_rm::score_path(path, c, z));
          }
          const double j = jitter_at_fov(curve, target_fov);
          if (std::isfinite(j) && j < best_clip) {
            best_clip = j;
            oracle_setting[c.name] = spec;
          }
        }
      }
      oracle[c.name] = best_clip;
    }

    // 3. Summary and plots per val kind.
    std::ofstream md(fs::path(out_dir) / "summary.md");
    md << "# Path sweep (dvs_path_sweep)\n\n";
    if (corruption.enabled()) {
      md << "Gyro corrupted (" << core::training::to_string(corruption)
         << "): methods see the measured gyro; scores are of the camera the viewer sees "
            "(V * M^-1 * T) against the true motion.\n\n";
    }
    md << "EIS tuned on the train split's real-motion clips at "
          "kept FOV "
       << target_fov << ": **" << best << "** (time constant : look-ahead, s), mean HF " << best_px
       << " px.\n\nOnline Gaussian (local linear fit, window ending at the look-ahead) tuned the "
          "same "
          "way: "
       << gauss_line
       << " (sigma : look-ahead, s; mean HF).\n\nScores: geometric mean over clips of the "
          "high-frequency residual of the virtual "
          "camera's "
          "frame-to-frame rotation (0.25 s Gaussian low-pass removed), in input pixels at the "
          "centre and corners; kept FOV = 1 / the crop the path needs. Paths are noise-free.\n";
    std::set<std::string> kinds;
    for (const Clip& c : clips) {
      if (c.split == "val") {
        kinds.insert(c.kind);
      }
    }
    for (const std::string& kind : kinds) {
      const MeanTable t = means(rows, "val", kind);
      md << "\n## val, " << kind << " (" << t.begin()->second.begin()->second.n << " clips)\n\n"
         << "| method | zoom | HF px | HF deg | kept FOV | at limit | residual vs truth deg |\n"
            "|---|---|---|---|---|---|---|\n";
      std::vector<bench_rm::Curve> curves;
      for (const MethodSpec& m : methods) {
        const auto it = t.find(m.label);
        if (it == t.end()) {
          continue;
        }
        bench_rm::Curve cv{m.label, color_for(curves.size()), {}, {}};
        for (const auto& [z, mean] : it->second) {
          char buf[256];
          std::snprintf(buf, sizeof buf, "| %s | %.2f | %.4f | %.5f | %.4f | %.3f | %.5f |\n",
                        m.label.c_str(), z, mean.hf_px, mean.hf_deg, mean.fov, mean.at_limit,
                        mean.residual);
          md << buf;
          cv.x.push_back(mean.fov);
          cv.y.push_back(mean.hf_px);
        }
        curves.push_back(std::move(cv));
      }
      md << "\nAt kept FOV " << target_fov
         << " (each clip interpolated along its own zoom curve, flat past its largest zoom; "
            "geometric mean over clips):\n\n";
      const double eis = clip_mean_at_fov(rows, "val", kind, eis_tuned.label, target_fov);
      double gauss = std::nan("");
      for (const MethodSpec& m : methods) {
        if (m.kind == MethodSpec::Kind::kGaussian && m.gaussian_lookahead_s < 0.0 &&
            t.count(m.label)) {
          gauss = clip_mean_at_fov(rows, "val", kind, m.label, target_fov);
        }
      }
      double log_oracle = 0.0;
      int n_oracle = 0;
      std::string settings;
      for (const Clip& c : clips) {
        if (c.split == "val" && c.kind == kind && oracle.count(c.name)) {
          log_oracle += std::log(std::max(1e-12, oracle[c.name]));
          ++n_oracle;
          settings += (settings.empty() ? "" : ", ") + c.name + " " + oracle_setting[c.name];
        }
      }
      const double eis_oracle = std::exp(log_oracle / std::max(1, n_oracle));
      for (const MethodSpec& m : methods) {
        if (!t.count(m.label)) {
          continue;
        }
        const double j = clip_mean_at_fov(rows, "val", kind, m.label, target_fov);
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "- %s: %.4f px (%.3f x tuned EIS, %.3f x EIS oracle, %.3f x offline "
                      "Gaussian)\n",
                      m.label.c_str(), j, j / eis, j / eis_oracle, j / gauss);
        md << buf;
      }
      md << "- EIS oracle (best grid setting per clip, picked on the val clip itself): "
         << eis_oracle << " px (" << settings << ")\n";
      bench_rm::write_curve_plot(
          (fs::path(out_dir) / ("jitter_vs_fov_" + kind + ".png")).string(),
          "val " + kind + ": HF jitter vs kept FOV (zoom sweep, crop limit on)",
          "kept FOV (1 / crop needed)", "HF jitter, px", curves);
    }
    std::cout << "dvs_path_sweep: wrote " << out_dir
              << "/{sweep.csv,tuning.csv,summary.md,*.png}\n";
  } catch (const std::exception& e) {
    std::cerr << "dvs_path_sweep: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
