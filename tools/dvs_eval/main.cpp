// dvs_eval: the metrics of design.md §7 between an input and a stabilized video, and the
// gyro-only baselines (--stabilize) that the comparison script runs.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>

#include "dvs/core/recording/recording.hpp"
#include "dvs/core/sensors/paper_dataset.hpp"
#include "dvs/core/smoothing/camera_path_csv.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/video/gyro_stabilize.hpp"
#include "dvs/video/image_motion.hpp"
#include "dvs/video/path_metrics.hpp"
#include "dvs/video/path_plot.hpp"
#include "dvs/video/video_io.hpp"
#include "dvs/video/video_metrics.hpp"
#include "dvs/video/video_recording.hpp"
#include "report.hpp"

namespace {

const char* kUsage = R"(usage:
  dvs_eval --input IN.mp4 --output OUT.mp4 [options]      metrics of OUT as a stabilization of IN
  dvs_eval --stabilize METHOD --input IN.mp4 --dataset DIR --output OUT.mp4 [options]
                                                          render a gyro-only baseline

metrics (design.md §7): gray frames at --width px, SIFT + 0.7 ratio test + RANSAC homography
input->output per frame: distortion (singular value ratio, worst frame), FOV ratio (1 / scale),
correlation (patch NCC of the warped input vs the output); stability (low-frequency energy of the
chained output->output homographies, translation and rotation averaged). Frames whose matching
fails are counted, never filled in.
  --label TEXT          name in the table (the output's file name)
  --json FILE           write the report (per-frame values included)
  --width PX            working width (640)
  --max-frames N        evaluate the first N frames only
  --truth FILE          true intended path CSV (t_ns,qx,qy,qz,qw), e.g. dvs_synth's intended.csv
  --path FILE           the stabilized output's camera path: dvs_run's --path-csv as written
                        (its virtual poses) or a pose CSV (t_ns,qx,qy,qz,qw)
  --focal PX            focal length in the video's pixels (1511.8), for the residual and for the
                        path stability: the stability score of --path's ideal pinhole views, free
                        of the matcher's error (reported beside the measured one)
  --plot FILE.png       plot the paths per axis (--path, --truth, and --real when given)
  --real FILE           the real camera path, for the plot (dvs_run's --path-csv: its real poses)
  --side-by-side FILE   write input | output side by side as a video
  --image-motion        also the high-frequency image motion of input and output, from KLT
                        tracks (px at --width, after removing a 0.25 s low-pass); the output's
                        divided by --zoom (default 1) so both are at the input's scale

stabilize:
  --stabilize METHOD    none | exponential | gaussian
  --dataset PATH        the sensor log: a paper-layout folder (dvs_synth writes one), a .gcsv, a
                        dvs-sensors CSV or a phone capture, read as dvs_run reads it
  --calibration FILE    its calibration (default: the one beside it, if any)
  --width-over-focal R  W / f of the camera (1.27); the principal point is the frame centre
  --zoom Z              crop of the virtual camera (1.15)
  --path-out FILE       write the virtual path (one pose per frame centre)
  --real-out FILE       write the real path at the frame centres
  --codec C             mp4v | h264 (mp4v)
  --help
)";

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "dvs_eval: " << msg << "\n(run dvs_eval --help for the options)\n";
  std::exit(2);
}

double to_double(const std::string& key, const std::string& v) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0')
    usage_error(key + " expects a number, got '" + v + "'");
  return d;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out)
    throw std::runtime_error(path + ": cannot write");
}

void side_by_side(const std::string& a_path, const std::string& b_path, const std::string& out) {
  dvs::video::VideoReader a(a_path), b(b_path);
  const int h = std::min(360, a.info().height);
  auto scaled = [h](const cv::Mat& f) {
    cv::Mat s;
    cv::resize(f, s, {std::max(2, f.cols * h / f.rows) & ~1, h}, 0, 0, cv::INTER_AREA);
    return s;
  };
  cv::Mat fa, fb, joined;
  std::optional<dvs::video::VideoWriter> w;
  while (a.read(fa) && b.read(fb)) {
    cv::hconcat(scaled(fa), scaled(fb), joined);
    cv::putText(joined, "input", {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {255, 255, 255}, 2);
    cv::putText(joined, "output", {joined.cols / 2 + 10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.7,
                {255, 255, 255}, 2);
    if (!w)
      w.emplace(out, joined.size(), a.info().fps > 0 ? a.info().fps : 30.0);
    w->write(joined);
  }
  if (!w)
    throw std::runtime_error(out + ": no frames to write");
  w->close();
}

int run_stabilize(std::map<std::string, std::string>& opt) {
  using namespace dvs;
  for (const char* k : {"--input", "--dataset", "--output"}) {
    if (!opt.count(k))
      usage_error(std::string("--stabilize needs ") + k);
  }
  const video::VideoInfo info = video::probe_video(opt["--input"]);
  const double wf = opt.count("--width-over-focal")
                        ? to_double("--width-over-focal", opt["--width-over-focal"])
                        : 1.27;
  // The recording through the one loader, with the focal length the baselines assume.
  core::RecordingHints hints;
  hints.sensors = opt["--dataset"];
  hints.video_width = info.width;
  hints.video_height = info.height;
  hints.focal_px = info.width / wf;
  if (opt.count("--calibration"))
    hints.calibration = opt["--calibration"];
  const video::VideoRecording vr = video::open_video_recording(opt["--input"], hints);
  const core::Recording& rec = vr.recording;
  for (const auto& w : rec.warnings)
    std::cerr << "dvs_eval: warning: " << w << "\n";
  const core::SensorLog& log = rec.log;
  video::GyroStabilizeOptions so;
  so.method = video::parse_gyro_baseline(opt["--stabilize"]);
  if (opt.count("--zoom"))
    so.zoom = to_double("--zoom", opt["--zoom"]);
  if (opt.count("--codec"))
    so.codec = video::parse_codec(opt["--codec"]);
  const auto r = video::stabilize_with_baseline(opt["--input"], log, opt["--output"], so);
  if (opt.count("--path-out"))
    core::smoothing::write_pose_csv(opt["--path-out"], r.virtual_path);
  if (opt.count("--real-out"))
    core::smoothing::write_pose_csv(opt["--real-out"], r.real_path);
  std::printf(
      "dvs_eval: %s baseline: %ld frames in %.2f s (%.1f fps, decode + render + encode)%s\n",
      video::to_string(so.method), r.frames, r.seconds, r.frames / std::max(r.seconds, 1e-9),
      r.mesh_not_converged ? " (some mesh vertices did not converge)" : "");
  return 0;
}

int run_metrics(std::map<std::string, std::string>& opt) {
  using namespace dvs;
  for (const char* k : {"--input", "--output"}) {
    if (!opt.count(k))
      usage_error(std::string("missing ") + k);
  }
  video::EvalOptions eo;
  if (opt.count("--width"))
    eo.work_width = static_cast<int>(to_double("--width", opt["--width"]));
  if (opt.count("--max-frames")) {
    eo.max_frames = static_cast<long>(to_double("--max-frames", opt["--max-frames"]));
  }
  tools::Report rep;
  rep.input = opt["--input"];
  rep.output = opt["--output"];
  rep.label =
      opt.count("--label") ? opt["--label"] : std::filesystem::path(rep.output).filename().string();
  rep.metrics = video::evaluate_videos(rep.input, rep.output, eo);
  std::optional<core::smoothing::PosePath> truth, path, real;
  if (opt.count("--truth"))
    truth = core::smoothing::read_pose_csv(opt["--truth"]);
  if (opt.count("--path"))
    path = core::smoothing::read_path_any(opt["--path"]);
  if (opt.count("--real"))
    real = core::smoothing::read_path_any(opt["--real"], /*real=*/true);
  if (truth && path) {
    video::PathResidualOptions po;
    if (opt.count("--focal"))
      po.focal_px = to_double("--focal", opt["--focal"]);
    rep.residual = video::path_residual(*path, *truth, po);
    rep.path_stability = video::path_stability(*path, po.focal_px, rep.metrics.output_width,
                                               rep.metrics.output_height);
  } else if (truth || path) {
    usage_error("--truth and --path go together");
  }
  if (opt.count("--image-motion")) {
    // What a viewer sees, from the pictures alone: both videos at the same analysis width, the
    // output's pixels divided by its zoom so both are at the input's scale.
    video::ImageMotionOptions mo;
    mo.analysis_width = eo.work_width;
    mo.max_frames = eo.max_frames > 0 ? eo.max_frames : -1;
    rep.image_motion_input = video::measure_image_motion(video::VideoSource(rep.input), mo);
    mo.pixel_scale = opt.count("--zoom") ? to_double("--zoom", opt["--zoom"]) : 1.0;
    rep.image_motion_output = video::measure_image_motion(video::VideoSource(rep.output), mo);
  }
  std::cout << tools::format_table(rep);
  if (opt.count("--json"))
    write_text(opt["--json"], tools::format_json(rep));
  if (opt.count("--plot")) {
    std::vector<video::PlotSeries> s;
    const core::smoothing::PosePath* first = path    ? &*path
                                             : real  ? &*real
                                             : truth ? &*truth
                                                     : nullptr;
    if (!first)
      usage_error("--plot needs --path, --real or --truth");
    const core::TimeNs t0 = first->t_ns.front();
    const core::TimeNs t1 = first->t_ns.back();
    auto clipped = [&](const core::smoothing::PosePath& p) {
      core::smoothing::PosePath c;
      for (std::size_t k = 0; k < p.size(); ++k) {
        if (p.t_ns[k] >= t0 && p.t_ns[k] <= t1)
          c.push_back(p.t_ns[k], p.q[k]);
      }
      return c;
    };
    const core::Quat ref = first->q.front();
    if (real)
      s.push_back(video::path_series(clipped(*real), ref, t0, "real", {60, 60, 220}));
    if (path)
      s.push_back(video::path_series(clipped(*path), ref, t0, "virtual", {200, 120, 0}));
    if (truth)
      s.push_back(video::path_series(clipped(*truth), ref, t0, "truth", {40, 160, 40}));
    const cv::Mat img = video::plot_series(s, rep.label + ": camera paths", "deg");
    if (!cv::imwrite(opt["--plot"], img))
      throw std::runtime_error(opt["--plot"] + ": cannot write");
  }
  if (opt.count("--side-by-side"))
    side_by_side(rep.input, rep.output, opt["--side-by-side"]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::map<std::string, int> keys = {
      {"--input", 1},     {"--output", 1},      {"--label", 1},
      {"--json", 1},      {"--width", 1},       {"--max-frames", 1},
      {"--truth", 1},     {"--path", 1},        {"--focal", 1},
      {"--plot", 1},      {"--real", 1},        {"--side-by-side", 1},
      {"--stabilize", 1}, {"--dataset", 1},     {"--width-over-focal", 1},
      {"--zoom", 1},      {"--path-out", 1},    {"--real-out", 1},
      {"--codec", 1},     {"--calibration", 1}, {"--image-motion", 0},
      {"--help", 0}};
  std::map<std::string, std::string> opt;
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    const auto it = keys.find(key);
    if (it == keys.end())
      usage_error("unknown option '" + key + "'");
    if (key == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (it->second == 0) {
      opt[key].assign(1, '1');
      continue;
    }
    if (i + 1 >= argc)
      usage_error(key + " needs a value");
    opt[key] = argv[++i];
  }
  if (argc == 1) {
    std::cout << kUsage;
    return 2;
  }
  try {
    return opt.count("--stabilize") ? run_stabilize(opt) : run_metrics(opt);
  } catch (const std::exception& e) {
    std::cerr << "dvs_eval: " << e.what() << "\n";
    return 1;
  }
}
