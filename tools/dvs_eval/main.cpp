// dvs_eval: the metrics of docs/architecture.md §7 between an input and a stabilized video, and the
// gyro-only baselines (--stabilize) that the comparison script runs.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/recording/recording.hpp"
#include "dvs/core/sensors/paper_dataset.hpp"
#include "dvs/core/sensors/plausibility.hpp"
#include "dvs/core/smoothing/camera_path_csv.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/tools/cli.hpp"
#include "dvs/video/gyro_stabilize.hpp"
#include "dvs/video/image_motion.hpp"
#include "dvs/video/path_metrics.hpp"
#include "dvs/video/path_plot.hpp"
#include "dvs/video/video_io.hpp"
#include "dvs/video/video_metrics.hpp"
#include "dvs/video/video_probe.hpp"
#include "dvs/video/video_recording.hpp"
#include "options.hpp"
#include "report.hpp"

namespace {

using dvs::eval_tool::Args;
using dvs::tools::UsageError;

void side_by_side(const std::string& a_path, const std::string& b_path, const std::string& out,
                  dvs::core::Overwrite policy) {
  dvs::video::EncodeOptions encode;
  encode.codec = dvs::video::Codec::kMp4v;
  encode.overwrite = policy;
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
      w.emplace(out, joined.size(), a.info().fps > 0 ? a.info().fps : 30.0, encode);
    w->write(joined);
  }
  if (!w)
    throw std::runtime_error(out + ": no frames to write");
  w->close();
}

// Every output is checked before any work: none may be an input (a --config file included) or
// another output, each one's folder must exist, and an existing one is replaced only with -y.
void check_outputs(const Args& a, std::vector<dvs::core::NamedPath> inputs,
                   const std::vector<dvs::core::NamedPath>& outputs) {
  for (const std::string& c : a.config_files)
    inputs.push_back({"--config file", c});
  dvs::core::check_distinct_files(inputs, outputs);
  for (const auto& o : outputs) {
    if (!o.path.empty())
      dvs::core::check_output_target(o.path, a.overwrite);
  }
}

int run_stabilize(const Args& a) {
  using namespace dvs;
  const std::vector<core::NamedPath> outputs{
      {"--output", a.output}, {"--path-out", a.path_out}, {"--real-out", a.real_out}};
  std::vector<core::NamedPath> inputs{
      {"--input", a.input}, {"--dataset", a.dataset}, {"--calibration", a.calibration}};
  check_outputs(a, inputs, outputs);
  const video::VideoInfo info = video::probe_video(a.input);
  // The recording through the one loader, with the focal length the baselines assume.
  core::RecordingHints hints;
  hints.sensors = a.dataset;
  hints.video_width = info.width;
  hints.video_height = info.height;
  hints.focal_px = info.width / a.width_over_focal;
  hints.calibration = a.calibration;
  const video::VideoRecording vr = video::open_video_recording(a.input, hints);
  const core::Recording& rec = vr.recording;
  for (const auto& w : rec.warnings)
    std::cerr << "dvs_eval: warning: " << w << "\n";
  // The files the loader found (the log beside the video, its calibration) are inputs too.
  for (const std::string& f : rec.files_read)
    inputs.push_back({"file of the recording", f});
  check_outputs(a, inputs, outputs);
  const core::SensorLog& log = rec.log;
  video::GyroStabilizeOptions so;
  so.method = video::parse_gyro_baseline(a.stabilize);
  if (a.zoom)
    so.zoom = *a.zoom;
  if (!a.codec.empty())
    so.codec = video::parse_codec(a.codec);
  so.overwrite = a.overwrite;
  const auto r = video::stabilize_with_baseline(a.input, log, a.output, so);
  if (!a.path_out.empty())
    core::smoothing::write_pose_csv(a.path_out, r.virtual_path, a.overwrite);
  if (!a.real_out.empty())
    core::smoothing::write_pose_csv(a.real_out, r.real_path, a.overwrite);
  std::printf(
      "dvs_eval: %s baseline: %ld frames in %.2f s (%.1f fps, decode + render + encode)%s\n",
      video::to_string(so.method), r.frames, r.seconds, r.frames / std::max(r.seconds, 1e-9),
      r.mesh_not_converged ? " (some mesh vertices did not converge)" : "");
  return 0;
}

// Scores of two videos of different lengths would silently cover the shorter one only: refused,
// unless --max-frames asks for a prefix both have.
void check_lengths(const Args& a, long in_frames, long out_frames) {
  if (in_frames == out_frames)
    return;
  if (a.max_frames > 0 && a.max_frames <= std::min(in_frames, out_frames))
    return;
  throw std::runtime_error(a.input + " has " + std::to_string(in_frames) + " frames, " +
                           a.stabilized + " " + std::to_string(out_frames) +
                           ": they are not one clip before and after stabilization (give "
                           "--max-frames N, N <= " +
                           std::to_string(std::min(in_frames, out_frames)) +
                           ", to score the first N of both)");
}

int run_metrics(const Args& a) {
  using namespace dvs;
  check_outputs(a,
                {{"--input", a.input},
                 {"--stabilized", a.stabilized},
                 {"--truth", a.truth},
                 {"--path", a.path},
                 {"--real", a.real}},
                {{"--json", a.json}, {"--plot", a.plot}, {"--side-by-side", a.side_by_side}});
  if (!a.plot.empty() && !cv::haveImageWriter(a.plot))
    throw UsageError("--plot " + a.plot + ": no image format for its extension (use .png)");
  const video::VideoInfo in_info = video::probe_video(a.input);
  const video::VideoInfo out_info = video::probe_video(a.stabilized);
  check_lengths(a, in_info.frame_count, out_info.frame_count);
  if (a.focal_px)  // as a field of view of the video, before any work
    core::check_focal_length(*a.focal_px, in_info.width, "--focal");
  std::optional<core::smoothing::PosePath> truth, path, real;
  if (!a.truth.empty())
    truth = core::smoothing::read_pose_csv(a.truth);
  if (!a.path.empty()) {
    path = core::smoothing::read_path_any(a.path);
    if (static_cast<long>(path->size()) != out_info.frame_count) {
      throw std::runtime_error(a.path + ": " + std::to_string(path->size()) + " poses for the " +
                               std::to_string(out_info.frame_count) + " frames of " + a.stabilized +
                               " (--path needs one pose per frame)");
    }
  }
  if (!a.real.empty())
    real = core::smoothing::read_path_any(a.real, /*real=*/true);
  video::EvalOptions eo;
  eo.work_width = a.width;
  eo.max_frames = a.max_frames;
  tools::Report rep;
  rep.input = a.input;
  rep.output = a.stabilized;
  rep.label = !a.label.empty() ? a.label : std::filesystem::path(rep.output).filename().string();
  rep.metrics = video::evaluate_videos(rep.input, rep.output, eo);
  if (truth && path) {
    video::PathResidualOptions po;
    if (a.focal_px)
      po.focal_px = *a.focal_px;
    rep.residual = video::path_residual(*path, *truth, po);
    rep.path_stability = video::path_stability(*path, po.focal_px, rep.metrics.output_width,
                                               rep.metrics.output_height);
  }
  if (a.image_motion) {
    // What a viewer sees, from the pictures alone: both videos at the same analysis width, the
    // output's pixels divided by its zoom so both are at the input's scale.
    video::ImageMotionOptions mo;
    mo.analysis_width = eo.work_width;
    mo.max_frames = eo.max_frames > 0 ? eo.max_frames : -1;
    rep.image_motion_input = video::measure_image_motion(video::VideoSource(rep.input), mo);
    mo.pixel_scale = a.zoom.value_or(1.0);
    rep.image_motion_output = video::measure_image_motion(video::VideoSource(rep.output), mo);
  }
  std::cout << tools::format_table(rep);
  if (!a.json.empty())
    core::write_file_safely(a.json, tools::format_json(rep), a.overwrite);
  if (!a.plot.empty()) {
    std::vector<video::PlotSeries> s;
    const core::smoothing::PosePath* first = path ? &*path : real ? &*real : &*truth;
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
    std::vector<unsigned char> png;
    if (!cv::imencode(std::filesystem::path(a.plot).extension().string(), img, png))
      throw std::runtime_error(a.plot + ": cannot encode an image for its extension");
    core::write_file_safely(a.plot, std::string(png.begin(), png.end()), a.overwrite);
  }
  if (!a.side_by_side.empty())
    side_by_side(rep.input, rep.output, a.side_by_side, a.overwrite);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (const auto status = dvs::eval_tool::parse_args(argc, argv, a))
    return *status;
  return dvs::tools::run_tool(
      "dvs_eval", [&] { return a.stabilize.empty() ? run_metrics(a) : run_stabilize(a); });
}
