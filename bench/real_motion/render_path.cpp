// dvs_render_path: renders a recording's video through dvs's own rotation pipeline and renderer
// (the same mesh and remap as dvs_eval's gyro baselines) along a chosen virtual path: a gyro-only
// baseline with any setting, or a path computed elsewhere (dvs_run's --path-csv), optionally
// rotated by a tiny constant offset. A constant offset does not change the path's jitter, so the
// change it makes in an image metric is that metric's noise (resampling, encoding, matching).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "dvs/core/sensors/reference_camera.hpp"
#include "dvs/core/smoothing/camera_path_csv.hpp"
#include "dvs/tools/cli.hpp"
#include "dvs/video/gyro_stabilize.hpp"
#include "dvs/video/video_probe.hpp"
#include "dvs/video/video_recording.hpp"
#include "sweep_methods.hpp"

using namespace dvs;

namespace {

constexpr const char* kHelp =
    R"(usage: dvs_render_path -i VIDEO --dataset LOG (--method M | --path CSV) -o OUT [options]

Renders a recording's video through dvs's rotation pipeline and renderer (the mesh and remap of
dvs_eval's gyro baselines) along a chosen virtual path, with the crop limit. A constant
--perturb-deg rotation leaves the path's jitter unchanged, so what it changes in an image metric
is that metric's noise.

  -i, --input VIDEO     the video
  --dataset LOG         its sensor log: a paper-layout folder, .gcsv, dvs-sensors CSV or phone
                        capture, read as dvs_run reads it
  --method M            none | eis:TAU:LOOKAHEAD | gaussian:SIGMA[:LOOKAHEAD], seconds (none)
  --path CSV            render this virtual path instead (dvs_run's --path-csv, or
                        t_ns,qx,qy,qz,qw)
  --perturb-deg D       rotate every virtual pose by this constant angle, 0..1 (0)
  --perturb-axis A      its axis: x, y or z (y)
  --zoom Z              crop of the virtual camera, 1..3 (1.15)
  --width-over-focal R  W / f, overriding the log's focal length (default: the log's, else 1.27)
  -o, --output FILE     the rendered video (H.264)
  -y, --overwrite       replace an existing output
)";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app;
  dvs::tools::configure(app, "dvs_render_path", kHelp);
  std::string input, dataset, method = "none", path_csv, output, axis = "y";
  double zoom = 1.15, width_over_focal = core::kReferenceWidthOverFocal, perturb_deg = 0.0;
  bool overwrite = false;
  app.add_option("-i,--input", input, "the video")->required()->check(CLI::ExistingFile);
  app.add_option("--dataset", dataset,
                 "its sensor log (a paper-layout folder, .gcsv, dvs-sensors CSV, phone capture)")
      ->required()
      ->check(CLI::ExistingPath);
  app.add_option("--method", method,
                 "none | eis:TAU:LOOKAHEAD | gaussian:SIGMA[:LOOKAHEAD] (seconds)");
  app.add_option("--path", path_csv,
                 "render this virtual path instead (dvs_run's --path-csv or t_ns,qx,qy,qz,qw)")
      ->check(CLI::ExistingFile);
  app.add_option("--perturb-deg", perturb_deg, "rotate every virtual pose by this constant angle")
      ->check(dvs::tools::number_in(0.0, 1.0));
  app.add_option("--perturb-axis", axis, "axis of the perturbation: x, y or z")
      ->check(CLI::IsMember({"x", "y", "z"}));
  app.add_option("--zoom", zoom, "crop of the virtual camera")
      ->check(dvs::tools::number_in(1.0, 3.0));
  CLI::Option* wf = app.add_option("--width-over-focal", width_over_focal,
                                   "W / f, overriding the log's focal length (default: the log's, "
                                   "else 1.27 as dvs_run assumes)")
                        ->check(dvs::tools::number_in(0.1, 10.0));
  app.add_option("-o,--output", output, "the rendered video")->required();
  app.add_flag("-y,--overwrite", overwrite, "replace an existing output");
  if (const auto status = dvs::tools::parse(app, argc, argv)) {
    return *status;
  }
  try {
    if (std::filesystem::exists(output) && !overwrite) {
      std::cerr << "dvs_render_path: " << output << " exists (give -y to replace it)\n";
      return 2;
    }
    if (std::filesystem::exists(output) && std::filesystem::equivalent(output, input)) {
      std::cerr << "dvs_render_path: the output is the input\n";
      return 2;
    }
    const video::VideoInfo info = video::probe_video(input);
    core::RecordingHints hints;
    hints.sensors = dataset;
    hints.video_width = info.width;
    hints.video_height = info.height;
    if (wf->count() > 0) {
      hints.focal_px = info.width / width_over_focal;
    }
    const video::VideoRecording vr = video::open_video_recording(input, hints);
    video::GyroStabilizeOptions so;
    so.zoom = zoom;
    so.codec = video::Codec::kH264;
    if (!path_csv.empty()) {
      so.given_path = core::smoothing::read_path_any(path_csv);
    } else {
      const bench_rm::MethodSpec m = bench_rm::parse_method(method);
      switch (m.kind) {
        case bench_rm::MethodSpec::Kind::kNone:
          so.method = video::GyroBaseline::kNone;
          break;
        case bench_rm::MethodSpec::Kind::kEis:
          so.method = video::GyroBaseline::kExponential;
          so.exponential.time_constant_ns = static_cast<core::TimeNs>(m.tau_s * 1e9);
          so.exponential.lookahead_ns = static_cast<core::TimeNs>(m.lookahead_s * 1e9);
          break;
        case bench_rm::MethodSpec::Kind::kGaussian:
          so.method = video::GyroBaseline::kGaussian;
          so.gaussian.sigma_ns = static_cast<core::TimeNs>(m.sigma_s * 1e9);
          so.gaussian.max_future_ns = m.gaussian_lookahead_s < 0.0
                                          ? -1
                                          : static_cast<core::TimeNs>(m.gaussian_lookahead_s * 1e9);
          break;
        case bench_rm::MethodSpec::Kind::kLearned:
          throw std::invalid_argument("learned paths come from dvs_run: give its --path-csv");
      }
    }
    if (perturb_deg > 0.0) {
      core::smoothing::PosePath base = video::baseline_virtual_path(vr.recording.log, so);
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      v[axis == "x" ? 0 : axis == "y" ? 1 : 2] = perturb_deg * M_PI / 180.0;
      const core::Quat offset = core::smoothing::rotation_exp(v);
      for (core::Quat& q : base.q) {
        q = core::normalized(offset * q);
      }
      so.given_path = std::move(base);
      so.limit_to_crop = false;  // the base path is limited already; the offset is the point
    }
    const video::GyroStabilizeResult r =
        video::stabilize_with_baseline(input, vr.recording.log, output, so);
    std::printf("dvs_render_path: %ld frames in %.1f s -> %s\n", r.frames, r.seconds,
                output.c_str());
  } catch (const std::exception& e) {
    std::cerr << "dvs_render_path: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
