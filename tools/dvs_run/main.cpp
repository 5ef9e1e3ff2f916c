// dvs_run: stabilizes a video with its sensor logs (docs/architecture.md §4). A thin front over
// dvs::core::online::OnlineStabilizer and dvs::video::run_stabilizer.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/model/weights_search.hpp"
#include "dvs/core/online/frame_coverage.hpp"
#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sync/sync_evidence.hpp"
#include "dvs/engine/io/weights_file.hpp"
#include "dvs/tools/cli.hpp"
#include "dvs/video/lens_options.hpp"
#include "dvs/video/run_pipeline.hpp"
#include "dvs/video/run_time_sync.hpp"
#include "dvs/video/video_probe.hpp"
#include "dvs/video/video_recording.hpp"
#include "options.hpp"

namespace {

namespace fs = std::filesystem;
using dvs::core::TimeNs;

using dvs::run_tool::Args;

// The learned predictor's weight file (find_default_weights: --weights, DVS_WEIGHTS, beside the
// executable, the installed share/dvs, the source weights/ for build-tree runs); empty for the
// other predictors. No file for the default predictor is an error listing every place tried.
std::string resolve_weights(const Args& a, const char* argv0) {
  if (!a.predictor.empty() && a.predictor != "learned")
    return {};
  const auto lookup = dvs::core::model::find_default_weights(argv0, a.weights);
  if (lookup.found.empty()) {
    throw std::runtime_error(dvs::core::model::describe_search(lookup) +
                             "\ngive --weights FILE or set DVS_WEIGHTS, or choose --predictor "
                             "exponential for the gyro-only (EIS) baseline");
  }
  std::cerr << "dvs_run: weights " << lookup.found.string() << " (" << lookup.origin << ")\n";
  return lookup.found.string();
}

std::unique_ptr<dvs::core::online::VirtualPosePredictor> make_predictor(
    const Args& a, const std::string& weights) {
  std::string name = a.predictor.empty() ? "learned" : a.predictor;
  if (name == "learned") {
    try {
      std::optional<dvs::core::OutputOptions> output;
      if (a.soft_threshold)
        output = dvs::core::OutputOptions{*a.soft_threshold};
      auto learned = dvs::core::online::LearnedPredictor::load(weights, a.sensor_only, output);
      if (a.warmup_steps)
        learned->set_warmup_steps(*a.warmup_steps);
      return learned;
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("bad weights file: ") + e.what());
    }
  }
  if (name == "exponential" || name == "eis") {
    dvs::core::smoothing::ExponentialOptions eis;
    eis.time_constant_ns = static_cast<dvs::core::TimeNs>(std::llround(a.eis_tau_ms * 1e6));
    eis.lookahead_ns = static_cast<dvs::core::TimeNs>(std::llround(a.eis_lookahead_ms * 1e6));
    return std::make_unique<dvs::core::online::ExponentialPredictor>(eis);
  }
  if (name == "gaussian") {
    dvs::core::smoothing::GaussianOptions g;
    g.sigma_ns = static_cast<dvs::core::TimeNs>(std::llround(a.gaussian_sigma_ms * 1e6));
    g.max_future_ns = static_cast<dvs::core::TimeNs>(std::llround(a.gaussian_lookahead_ms * 1e6));
    return std::make_unique<dvs::core::online::GaussianPredictor>(g);
  }
  if (name == "none")
    return std::make_unique<dvs::core::online::RealPosePredictor>();
  throw std::invalid_argument("--predictor: expected learned, exponential, gaussian or none, got " +
                              name);
}

// Which frames the gyro covers: a frame needs the gyro over its own readout only, since the
// look-ahead and the history shrink at either end of the log (core::online::frame_coverage).
void check_coverage(const dvs::core::SensorLog& log, TimeNs lookahead, long video_frames,
                    bool allow_partial, dvs::video::RunOptions& ro) {
  if (video_frames > 0 && static_cast<long>(log.frames.size()) != video_frames) {
    std::cerr << "dvs_run: note: the container reports " << video_frames
              << " frames, the sensor log times " << log.frames.size() << "\n";
  }
  const dvs::core::online::FrameCoverage c =
      dvs::core::online::frame_coverage(log.frames, log.gyro, lookahead);
  if (!c.complete()) {
    if (!allow_partial || c.none()) {
      throw std::runtime_error(log.source + ": " + c.describe() +
                               (c.none() ? "" : " (--allow-partial stabilizes those)"));
    }
    std::cerr << "dvs_run: " << log.source << ": " << c.describe() << "; writing only those\n";
    ro.first_frame = static_cast<long>(c.first);
    ro.frame_count = static_cast<long>(c.end - c.first);
  }
  if (const std::string shrunk = c.describe_lookahead(); !shrunk.empty())
    std::cerr << "dvs_run: note: " << shrunk << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (const auto status = dvs::run_tool::parse_args(argc, argv, a))
    return *status;
  try {
    if (a.threads >= 0)
      cv::setNumThreads(a.threads);
    // Outputs are checked before anything is read or computed: none may be an input or another
    // output, each must be creatable, and existing ones are kept unless -y.
    const std::vector<dvs::core::NamedPath> outputs{{"-o output", a.output},
                                                    {"--side-by-side output", a.side_by_side},
                                                    {"--path-csv output", a.path_csv},
                                                    {"--plot output", a.plot}};
    std::vector<dvs::core::NamedPath> inputs{{"input", a.input},
                                             {"sensor log", a.hints.sensors},
                                             {"--calibration input", a.hints.calibration},
                                             {"--weights input", a.weights},
                                             {"--lens input", a.lens}};
    for (const std::string& c : a.config_files)
      inputs.push_back({"--config file", c});
    dvs::core::check_distinct_files(inputs, outputs);
    const std::string weights = resolve_weights(a, argv[0]);
    inputs.push_back({"weight file in use", weights});  // also when found through $DVS_WEIGHTS
    dvs::core::check_distinct_files(inputs, outputs);
    for (const auto& o : outputs) {
      if (!o.path.empty())
        dvs::core::check_output_target(o.path, a.overwrite);
    }
    // The encoder settings too (container for the extension, encoder, preset, pixel format).
    dvs::video::EncodeOptions encode;
    encode.codec = dvs::video::parse_codec(a.codec);
    encode.crf = a.crf;
    encode.preset = a.preset;
    encode.bitrate = a.bitrate;
    encode.pix_fmt = a.pix_fmt;
    encode.overwrite = a.overwrite;
    dvs::video::check_video_output(a.output, encode);
    if (!a.side_by_side.empty())
      dvs::video::check_video_output(a.side_by_side, encode);
    dvs::video::VideoRecording vr = dvs::video::open_video_recording(a.input, a.hints);
    // Every file the loader read (the log, a phone capture's gyro.txt and framestamp.txt, a
    // paper folder's logs, the calibration) is an input too.
    for (const std::string& f : vr.recording.files_read)
      inputs.push_back({"file of the recording", f});
    dvs::core::check_distinct_files(inputs, outputs);
    if (!vr.has_frames()) {
      throw std::runtime_error(a.input + ": the recording has no video or frame images (" +
                               vr.recording.sensor_path + " names none beside it)");
    }
    const dvs::video::VideoInfo& info = vr.info;
    for (const std::string& video_out : {a.output, a.side_by_side}) {
      if (const std::string w = dvs::video::rotation_dropped_by(video_out, info.rotation_deg);
          !video_out.empty() && !w.empty())
        std::cerr << "dvs_run: warning: " << w << "\n";
    }
    dvs::core::Recording& sensors = vr.recording;
    for (const std::string& w : sensors.warnings)
      std::cerr << "dvs_run: warning: " << w << "\n";
    // A truncated file ends before the frames its header counts (it is not the log's fault):
    // refused unless --allow-partial, which stabilizes the frames it holds.
    const std::string short_video = dvs::video::describe_short_video(vr);
    if (!short_video.empty()) {
      if (!a.allow_partial)
        throw std::runtime_error(short_video + " (--allow-partial stabilizes those)");
      std::cerr << "dvs_run: warning: " << short_video << "; writing only those\n";
    }
    if (a.auto_sync) {
      const dvs::video::AutoSyncOptions auto_sync;
      const dvs::core::SyncResult sr =
          dvs::video::estimate_video_time_offset(vr.source, sensors.log, auto_sync);
      // Only a measured offset is applied (dvs/core/sync/sync_evidence.hpp), never a guess.
      dvs::core::SyncOptions searched;
      searched.offset_min_ns = -auto_sync.search_ns;
      searched.offset_max_ns = auto_sync.search_ns;
      const dvs::core::SyncEvidence evidence = dvs::core::judge_sync(sr, searched);
      if (!evidence.informative)
        throw std::runtime_error("--time-offset-ms auto: " + vr.source.describe() +
                                 ": the time sync measured no offset: " + evidence.reason +
                                 "; give --time-offset-ms MS (0: the log's own clock)");
      for (auto& g : sensors.log.gyro)
        g.t_ns -= sr.offset_ns;
      for (auto& o : sensors.log.ois)
        o.t_ns -= sr.offset_ns;
      std::fprintf(stderr,
                   "dvs_run: time sync: sensor time offset %+.2f ms (median error %.2f px, "
                   "%.2f px before, %zu points)\n",
                   -static_cast<double>(sr.offset_ns) / 1e6, sr.median_px, sr.median_px_initial,
                   sr.points_used);
    }
    // The sensor file and calibration found beside the video are inputs too.
    inputs.push_back({"sensor log", sensors.sensor_path});
    inputs.push_back({"calibration", sensors.calibration_path});
    for (const auto& f : vr.source.files())
      inputs.push_back({"input frames", f.string()});
    // A log that names a lens profile file beside it (dvs_synth's) is read through that lens
    // unless --lens says otherwise.
    const std::string log_lens =
        a.lens.empty() ? dvs::video::lens_profile_named_by_log(sensors) : std::string();
    const std::string lens_file = a.lens.empty() ? log_lens : a.lens;
    inputs.push_back({"lens profile", log_lens});
    dvs::core::check_distinct_files(inputs, outputs);
    auto predictor = make_predictor(a, weights);

    dvs::video::RunOptions ro;
    ro.zoom = a.zoom;
    if (a.fov_deg) {
      const auto k = dvs::video::scale_intrinsics(*sensors.log.intrinsics, info.width, info.height);
      const double full = 2.0 * std::atan(0.5 * info.width / k.fx) * 180.0 / M_PI;
      if (!(*a.fov_deg > 1.0 && *a.fov_deg <= full))
        throw std::invalid_argument("--fov-deg must be in (1, " + std::to_string(full) + "]");
      ro.zoom = std::tan(0.5 * full * M_PI / 180.0) / std::tan(0.5 * *a.fov_deg * M_PI / 180.0);
      if (a.horizon_lock && a.crop_limit && !(ro.zoom > 1.0))
        throw std::invalid_argument(
            "--horizon-lock needs a crop margin, and --fov-deg " + std::to_string(*a.fov_deg) +
            " (the input's full field) leaves none; give a smaller --fov-deg or --no-crop-limit");
    }
    ro.mesh_rows = a.mesh_rows;
    ro.mesh_cols = a.mesh_cols;
    ro.pipeline = a.fixed ? dvs::core::online::RotationPipeline::kFixed
                          : dvs::core::online::RotationPipeline::kFloat;
    ro.limit_to_crop = a.crop_limit;
    if (!lens_file.empty()) {
      ro.lens = dvs::video::lens_option(lens_file, info.width, info.height);
      ro.lens_output = dvs::video::lens_output_option(a.lens_output);
    }
    if (a.horizon_lock) {
      ro.horizon = dvs::video::horizon_lock_option(*a.horizon_lock);
      ro.accel = dvs::video::accel_samples(sensors);
      if (ro.accel.empty())
        throw std::runtime_error("--horizon-lock: " + sensors.sensor_path +
                                 " has no accelerometer data (a .gcsv with ax,ay,az columns)");
    }
    ro.encode = encode;
    ro.flow_preset = dvs::video::parse_flow_preset(a.flow_preset);
    ro.flow_width = a.flow_width;
    ro.threaded = a.threads != 1;
    ro.path_csv = a.path_csv;
    ro.side_by_side = a.side_by_side;
    ro.plot_png = a.plot;
    check_coverage(sensors.log, predictor->lookahead_ns(),
                   short_video.empty() ? info.frame_count : 0, a.allow_partial, ro);
    if (a.max_frames >= 0) {
      ro.frame_count = ro.frame_count < 0 ? a.max_frames : std::min(ro.frame_count, a.max_frames);
    }
    if (!a.quiet) {
      ro.progress = [](long done, long total, double s) {
        const double fps = done / std::max(s, 1e-9);
        std::fprintf(stderr, "\rdvs_run: %ld/%ld frames, %.1f fps, ETA %.0f s   ", done, total, fps,
                     fps > 0 ? (total - done) / fps : 0.0);
      };
    }
    const auto& k = *sensors.log.intrinsics;
    std::cerr << "dvs_run: " << vr.source.describe() << " (" << info.width << "x" << info.height
              << "), " << dvs::core::format_name(sensors.format) << " sensors from "
              << sensors.sensor_path << " (axes: " << sensors.axis_source << ")";
    if (!sensors.calibration_path.empty())
      std::cerr << ", calibration " << sensors.calibration_path;
    std::fprintf(stderr, ", focal %.1f px (%s), readout %.2f ms",
                 ro.lens ? ro.lens->intrinsics().fx : k.fx,
                 ro.lens ? (a.lens.empty() ? "lens profile named by the log" : "--lens")
                         : sensors.intrinsics_source.c_str(),
                 static_cast<double>(sensors.log.frames.front().readout_ns) / 1e6);
    if (ro.lens)
      std::cerr << ", lens " << ro.lens->describe() << " (" << lens_file << ", output "
                << dvs::core::to_string(ro.lens_output) << ")";
    if (!sensors.lens_profile.empty())
      std::cerr << ", lens profile " << sensors.lens_profile
                << (!log_lens.empty() ? " (named by the log, read from " + log_lens + ")"
                    : ro.lens         ? std::string(" (named by the log; --lens applies)")
                              : std::string(" (not applied: pinhole model; give --lens FILE)"));
    if (ro.horizon)
      std::fprintf(stderr, ", horizon lock at %.2f deg (%zu accelerometer samples)",
                   ro.horizon->roll_rad * 180.0 / M_PI, ro.accel.size());
    std::cerr << "\n  predictor " << predictor->name()
              << (predictor->uses_flow() ? " with flow" : " sensor-only") << ", look-ahead "
              << predictor->lookahead_ns() / 1'000'000 << " ms";
    if (const auto* learned =
            dynamic_cast<const dvs::core::online::LearnedPredictor*>(predictor.get())) {
      std::cerr << ", soft threshold " << learned->model().options().output.soft_threshold;
      if (const auto& base = learned->model().options().base)
        std::cerr << ", steps on an online Gaussian (sigma " << base->sigma_ns / 1'000'000
                  << " ms, look-ahead " << base->lookahead_ns / 1'000'000 << " ms)";
    }
    std::cerr << (a.fixed ? ", fixed point" : "") << "\n";
    const auto r =
        dvs::video::run_stabilizer(vr.source, sensors.log, a.output, std::move(predictor), ro);
    if (!a.quiet)
      std::fputs("\n", stderr);
    std::fprintf(stderr,
                 "dvs_run: %ld frames in %.2f s (%.1f fps) -> %s [%s %s, %d streams copied]\n",
                 r.frames, r.seconds, r.frames / std::max(r.seconds, 1e-9), a.output.c_str(),
                 r.fourcc.c_str(), r.pix_fmt.c_str(), r.copied_streams);
    for (const std::string& note : r.notes)
      std::fprintf(stderr, "dvs_run: note: %s\n", note.c_str());
    if (r.frames_without_full_lookahead > 0 || r.missing_lookups > 0 || r.mesh_unconverged > 0) {
      std::fprintf(stderr,
                   "dvs_run: note: %ld frames without full look-ahead, %ld clamped lookups, %ld "
                   "unconverged mesh vertices\n",
                   r.frames_without_full_lookahead, r.missing_lookups, r.mesh_unconverged);
    }
    if (ro.horizon) {
      std::fprintf(stderr, "dvs_run: horizon lock on %ld frames, lowest strength %.2f%s\n",
                   r.horizon_frames, r.horizon_min_strength,
                   r.horizon_min_strength < 1.0 ? " (yielded to the crop margin)" : "");
    }
    if (a.profile) {
      const double n = std::max<double>(1.0, static_cast<double>(r.frames));
      const auto& s = r.stages;
      std::fprintf(
          stderr,
          "dvs_run: profile (ms per frame; decode, render and encode on their own threads)\n"
          "  decode %.2f  flow %.2f  model %.2f  mesh %.2f  render %.2f  encode %.2f  "
          "| wall %.2f\n",
          1e3 * s.decode / n, 1e3 * s.flow / n, 1e3 * s.model / n, 1e3 * s.mesh / n,
          1e3 * s.render / n, 1e3 * s.encode / n, 1e3 * r.seconds / n);
    }
  } catch (const dvs::core::OutputRefused& e) {
    std::cerr << "dvs_run: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "\ndvs_run: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
