// dvs_sync: clock offset, readout time, axis map (and focal length) of any recording, from
// features tracked in its frames; writes the calibration file every other tool reads.
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "dvs/core/recording/calibration.hpp"
#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sync/match_file.hpp"
#include "dvs/core/sync/sync_evidence.hpp"
#include "dvs/tools/cli.hpp"
#include "dvs/video/lens_options.hpp"
#include "dvs/video/recording_sync.hpp"
#include "options.hpp"

namespace {

namespace fs = std::filesystem;
using dvs::sync_tool::Args;

dvs::core::TimeNs ms_to_ns(double ms) {
  return std::llround(ms * 1e6);
}

// Outputs may not be an input, a file the recording was read from or each other; each must be
// creatable and, when it exists, replaceable under -y / -n. Checked before any tracking: first
// against the files named (before the recording is read), then against those it was read from.
void check_outputs(const Args& a, const std::vector<dvs::core::NamedPath>& outputs,
                   const dvs::video::VideoRecording* vr) {
  std::vector<dvs::core::NamedPath> inputs{{"input", a.input},
                                           {"--sensors log", a.sensors},
                                           {"--matches-in file", a.matches_in},
                                           {"--lens profile", a.lens}};
  for (const std::string& c : a.config_files)
    inputs.push_back({"--config file", c});
  if (vr) {
    for (const std::string& f : vr->recording.files_read)
      inputs.push_back({"file of the recording", f});
    for (const auto& f : vr->source.files())
      inputs.push_back({"input frames", f});
  }
  dvs::core::check_distinct_files(inputs, outputs);
  for (const auto& o : outputs) {
    if (vr && !o.path.empty())
      dvs::core::check_output_target(o.path, a.overwrite);
  }
}

int run(const Args& a) {
  using namespace dvs::core;
  check_outputs(a, {{"--matches-out file", a.matches_out}, {"-w calibration", a.calibration_out}},
                nullptr);
  RecordingHints hints;
  hints.sensors = a.sensors;
  hints.find_calibration = false;
  // Measuring a camera-stabilized file is allowed (the loader warns); stabilizing it is not.
  hints.in_camera_stabilization = InCameraStabilization::kAccept;
  hints.focal_px = a.focal_px;
  hints.fov_deg = a.fov_deg;
  // The raw columns, whatever the log's own orientation says: the fit applies the map itself, so
  // the maps it reports (and writes) are the log's columns' orientation, as dvs_run reads it.
  hints.axis_map = Eigen::Matrix3d::Identity();
  dvs::video::VideoRecording vr = dvs::video::open_video_recording(a.input, hints);
  const Recording& rec = vr.recording;
  for (const auto& w : rec.warnings) {
    std::printf("warning: %s\n", w.c_str());
  }
  if (!vr.has_frames()) {
    throw std::runtime_error(a.input + ": the recording has no video or frame images to track");
  }
  std::printf(
      "recording: %s, %s sensors from %s: %zu gyro samples, %zu frames, focal %.2f px (%s)\n",
      vr.source.describe().c_str(), format_name(rec.format), rec.sensor_path.c_str(),
      rec.log.gyro.size(), rec.log.frames.size(), rec.log.intrinsics->fx,
      rec.intrinsics_source.c_str());

  std::string out_path = a.calibration_out;
  if (a.write_calibration) {
    if (out_path.empty()) {
      out_path = calibration_candidates(rec.video_path.empty() ||
                                                rec.format == RecordingFormat::kPhoneCapture
                                            ? rec.sensor_path
                                            : rec.video_path)
                     .front();
    }
  }
  check_outputs(a, {{"--matches-out file", a.matches_out}, {"-w calibration", out_path}}, &vr);

  dvs::video::RecordingSyncOptions o;
  o.first = a.first;
  o.last = a.last;
  o.shift_lo = a.shift_lo;
  o.shift_hi = a.shift_hi;
  o.estimate_focal = a.estimate_focal;
  o.tracks.max_corners = a.max_corners;
  o.sync.offset_min_ns = -ms_to_ns(a.range_ms);
  o.sync.offset_max_ns = ms_to_ns(a.range_ms);
  o.sync.coarse_step_ns = ms_to_ns(a.step_ms);
  const TimeNs log_readout = rec.log.frames.front().readout_ns;
  o.sync.readout_ns =
      a.readout_ms ? ms_to_ns(*a.readout_ms) : (log_readout > 0 ? log_readout : 20'000'000);
  o.sync.estimate_readout = !a.fixed_readout;
  o.sync.readout_max_ns = std::max<TimeNs>(50'000'000, 2 * o.sync.readout_ns);
  o.sync.trim_fraction = a.trim;
  o.sync.huber_px = a.huber;
  if (a.axes == "all") {
    o.sync.axis_search = AxisSearch::kAll48;
  } else if (a.axes == "proper") {
    o.sync.axis_search = AxisSearch::kProper24;
  } else {
    o.sync.axis_search = AxisSearch::kFixed;
    o.sync.axis_map = camera_map_from_orientation(a.axes);
  }
  if (!a.matches_in.empty()) {
    o.matches = read_match_file(a.matches_in);
  }
  if (!a.lens.empty()) {
    o.lens = dvs::video::lens_option(a.lens, vr.info.width, vr.info.height);
    std::printf("lens: %s (%s)\n", o.lens->describe().c_str(), a.lens.c_str());
  }
  o.progress = [](const char* what) { std::fprintf(stderr, "dvs_sync: %s ...\n", what); };
  const dvs::video::RecordingSyncResult r = dvs::video::sync_recording(vr, o);
  // A fit that measured nothing (static scene, a gyro of noise, tied maps, an offset at the
  // search's edge) is reported, but nothing is written and the exit status is 1.
  const SyncEvidence evidence = judge_sync(r.sync, o.sync);
  if (!a.matches_out.empty() && evidence.informative) {
    write_match_file(a.matches_out, r.matches, a.overwrite);
  }
  std::printf("correspondences: %zu\n", r.matches.size());
  if (r.image_sequence) {
    std::printf("\npairing hypotheses (image N <-> 0-based frame-log row N+s):\n");
    std::printf("  %5s %12s %11s %6s %10s %10s %8s\n", "s", "offset_ms", "readout_ms", "axes",
                "median_px", "initial_px", "still_px");
    for (const auto& s : r.per_shift) {
      std::printf("  %5ld %12.3f %11.3f %6s %10.3f %10.3f %8.3f\n", s.shift, s.sync.offset_ns / 1e6,
                  s.sync.readout_ns / 1e6, orientation_from_camera_map(s.sync.axis_map).c_str(),
                  s.sync.median_px, s.sync.median_px_initial, s.sync.median_px_no_rotation);
    }
  }
  const SyncResult& s = r.sync;
  if (s.axis_map_costs.size() > 1) {
    const auto maps = all_axis_maps();
    std::vector<std::size_t> order(s.axis_map_costs.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      order[i] = i;
    }
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return s.axis_map_costs[x] < s.axis_map_costs[y];
    });
    std::printf("\nbest axis maps (Gyroflow orientation of the log's columns, coarse cost):");
    for (std::size_t k = 0; k < std::min<std::size_t>(5, order.size()); ++k) {
      std::printf(" %s %.3f", orientation_from_camera_map(maps[order[k]]).c_str(),
                  s.axis_map_costs[order[k]]);
    }
    std::printf("\n");
  }
  // The estimates only when they are measurements: a guess is not reported as a result.
  std::printf(evidence.informative ? "\nresult:\n" : "\nno result (not informative):\n");
  if (r.image_sequence && evidence.informative) {
    std::printf("  image N is frame-log row N%+ld (0-based; 1-based row N%+ld)\n", r.shift,
                r.shift + 1);
  }
  if (evidence.informative) {
    std::printf("  sensor time + %.3f ms = frame time; readout %.3f ms; axes %s (det %+.0f)\n",
                -s.offset_ns / 1e6, s.readout_ns / 1e6,
                orientation_from_camera_map(s.axis_map).c_str(), s.axis_map.determinant());
  }
  if (r.focal_estimated && evidence.informative) {
    std::printf("  focal %.2f px (started from %.2f px; median %.3f px there after sync)\n",
                r.intrinsics.fx, r.focal_px_initial, r.median_px_initial_focal);
  }
  std::printf("  median px: no rotation %.3f, before sync %.3f, after sync %.3f (%zu points)\n",
              s.median_px_no_rotation, s.median_px_initial, s.median_px, s.points_used);
  if (r.reflection) {
    std::printf(
        "  warning: the best axis map is a reflection. Physical gyro rates always fit a "
        "rotation, so the log's rates have the wrong sign (or its reader a wrong convention); "
        "the calibration keeps the best rotation only when --axes proper is used\n");
  }
  if (!evidence.informative) {
    std::fprintf(stderr, "dvs_sync: error: %s: not informative: %s; nothing written\n",
                 a.input.c_str(), evidence.reason.c_str());
    return 1;
  }
  if (a.write_calibration) {
    if (r.reflection) {
      std::fprintf(stderr, "dvs_sync: not writing a calibration with a reflection\n");
      return 1;
    }
    write_calibration(
        out_path, r.calibration("dvs_sync on " + vr.source.describe() + " with " + rec.sensor_path),
        a.overwrite);
    std::printf("wrote %s\n", out_path.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (const auto status = dvs::sync_tool::parse_args(argc, argv, a))
    return *status;
  return dvs::tools::run_tool("dvs_sync", [&] { return run(a); });
}
