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
#include "dvs/video/lens_options.hpp"
#include "dvs/video/recording_sync.hpp"

namespace {

namespace fs = std::filesystem;

constexpr const char* kHelp =
    R"(dvs_sync - estimate a recording's gyro-to-video clock offset, rolling-shutter readout,
gyro axis map (and, on request, focal length) from KLT features tracked between consecutive
frames, and write them as a calibration file that dvs_run, dvs_train and dvs_eval read.

usage: dvs_sync INPUT [options]

INPUT is what dvs_run takes: a video (its log beside it), a .gcsv or dvs sensor file with the
video beside it, or a recording folder (paper layout; phone capture with frames/). Existing
calibration files are ignored: the fit starts from the log as it is.

  --sensors PATH       the sensor log, when it is not found beside INPUT
  --first N --last M   frames to track (indices into the recording; default 0 .. 150)
  --shifts A:B         image sequences: file N <-> 0-based frame-log row N+s, s in A..B (-2:2)
  --offset-range-ms R  coarse offset search within +-R ms (200)
  --step-ms S          coarse step (1)
  --readout-ms T       readout to start from / to use (default: the log's, else 20)
  --fixed-readout      do not estimate the readout
  --axes WHICH         proper (the 24 rotations, default), all (also the 24 reflections: one
                       winning means a sign convention is wrong) or a Gyroflow orientation
                       string (fixed), e.g. XYZ
  --estimate-focal     fit the focal length too (needs rotation in the clip; panning is best)
  --focal PX           the focal length to start from (default: the log's, else width / 1.27)
  --camera-fov-deg D   alternatively: the camera's horizontal field of view
  --lens FILE          the camera's lens (a Gyroflow lens profile, scaled to the video): tracked
                       points are undistorted through it before the fit (not with
                       --estimate-focal)
  --trim F             fraction of smallest residuals in the cost (0.9)
  --huber PX           Huber threshold in px (2)
  --max-corners N      corners per frame (300)
  --matches-in FILE    read correspondences (dvs-matches,1) instead of tracking
  --matches-out FILE   write the tracked correspondences
  -w, --write-calibration [FILE]
                       write the result (default: STEM.calib.txt beside the video or log, or
                       dvs.calib.txt in a recording folder); an existing file needs -y
  -y, --overwrite      replace an existing calibration file
  -h, --help           this text

Output: median |gyro-predicted - tracked| in px before and after, the estimates, and one line
per pairing hypothesis (image sequences). Exit status 2 on usage errors, 1 on failures.
)";

struct Args {
  std::string input, sensors, matches_in, matches_out, axes = "proper", calibration_out, lens;
  bool write_calibration = false, overwrite = false, fixed_readout = false, estimate_focal = false;
  long first = 0, last = -1;
  int shift_lo = -2, shift_hi = 2;
  double range_ms = 200, step_ms = 1, trim = 0.9, huber = 2;
  std::optional<double> readout_ms, focal_px, fov_deg;
  int max_corners = 300;
};

[[noreturn]] void usage_error(const std::string& msg) {
  std::fprintf(stderr, "dvs_sync: %s (see --help)\n", msg.c_str());
  std::exit(2);
}

double number(const std::string& flag, const std::string& v, double lo, double hi) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(d)) {
    usage_error(flag + " expects a number, got '" + v + "'");
  }
  if (d < lo || d > hi) {
    usage_error(flag + " must be within [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "], got " + v);
  }
  return d;
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string f = argv[i];
    std::string inline_value;
    bool has_inline = false;
    if (f.rfind("--", 0) == 0 && f.find('=') != std::string::npos) {
      inline_value = f.substr(f.find('=') + 1);
      f = f.substr(0, f.find('='));
      has_inline = true;
    }
    if (f == "--help" || f == "-h") {
      std::fputs(kHelp, stdout);
      std::exit(0);
    }
    if (f == "--fixed-readout") {
      a.fixed_readout = true;
      continue;
    }
    if (f == "--estimate-focal") {
      a.estimate_focal = true;
      continue;
    }
    if (f == "-y" || f == "--overwrite") {
      a.overwrite = true;
      continue;
    }
    if (f == "-w" || f == "--write-calibration") {
      a.write_calibration = true;
      if (has_inline) {
        a.calibration_out = inline_value;
      } else if (i + 1 < argc && argv[i + 1][0] != '-' && !a.input.empty()) {
        a.calibration_out = argv[++i];
      }
      continue;
    }
    if (f.empty() || f[0] != '-') {
      if (!a.input.empty()) {
        usage_error("more than one input: " + a.input + " and " + f);
      }
      a.input = f;
      continue;
    }
    static const char* kKnown[] = {
        "--sensors",     "--first",      "--last",           "--shifts",     "--offset-range-ms",
        "--step-ms",     "--readout-ms", "--axes",           "--trim",       "--huber",
        "--max-corners", "--focal",      "--camera-fov-deg", "--matches-in", "--matches-out",
        "--lens"};
    if (std::find_if(std::begin(kKnown), std::end(kKnown), [&](const char* k) { return f == k; }) ==
        std::end(kKnown)) {
      usage_error("unknown option " + f);
    }
    if (!has_inline && i + 1 >= argc) {
      usage_error(f + " needs a value");
    }
    const std::string v = has_inline ? inline_value : argv[++i];
    if (f == "--lens") {
      a.lens = v;
    } else if (f == "--sensors") {
      a.sensors = v;
    } else if (f == "--first") {
      a.first = std::lround(number(f, v, 0, 1e9));
    } else if (f == "--last") {
      a.last = std::lround(number(f, v, 1, 1e9));
    } else if (f == "--shifts") {
      const auto colon = v.find(':');
      if (colon == std::string::npos) {
        usage_error("--shifts expects A:B");
      }
      a.shift_lo = static_cast<int>(number(f, v.substr(0, colon), -1000, 1000));
      a.shift_hi = static_cast<int>(number(f, v.substr(colon + 1), -1000, 1000));
    } else if (f == "--offset-range-ms") {
      a.range_ms = number(f, v, 0, 10000);
    } else if (f == "--step-ms") {
      a.step_ms = number(f, v, 0.01, 1000);
    } else if (f == "--readout-ms") {
      a.readout_ms = number(f, v, 0, 1000);
    } else if (f == "--axes") {
      a.axes = v;
    } else if (f == "--trim") {
      a.trim = number(f, v, 0.05, 1);
    } else if (f == "--huber") {
      a.huber = number(f, v, 0.01, 1000);
    } else if (f == "--max-corners") {
      a.max_corners = static_cast<int>(number(f, v, 4, 100000));
    } else if (f == "--focal") {
      a.focal_px = number(f, v, 1, 1e6);
    } else if (f == "--camera-fov-deg") {
      a.fov_deg = number(f, v, 1, 179);
    } else if (f == "--matches-in") {
      a.matches_in = v;
    } else if (f == "--matches-out") {
      a.matches_out = v;
    }
  }
  if (a.input.empty()) {
    usage_error("no input recording");
  }
  if (a.last >= 0 && a.last <= a.first) {
    usage_error("--last must be greater than --first");
  }
  if (a.shift_hi < a.shift_lo) {
    usage_error("--shifts A:B needs A <= B");
  }
  if (a.axes != "proper" && a.axes != "all") {
    try {
      dvs::core::camera_map_from_orientation(a.axes);
    } catch (const std::invalid_argument& e) {
      usage_error(std::string("--axes: ") + e.what());
    }
  }
  return a;
}

dvs::core::TimeNs ms_to_ns(double ms) {
  return std::llround(ms * 1e6);
}

int run(const Args& a) {
  using namespace dvs::core;
  RecordingHints hints;
  hints.sensors = a.sensors;
  hints.find_calibration = false;
  hints.focal_px = a.focal_px;
  hints.fov_deg = a.fov_deg;
  if (a.axes != "proper" && a.axes != "all") {
    hints.axis_map = Eigen::Matrix3d::Identity();  // the fit applies the map itself
  }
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
    if (fs::exists(out_path) && !a.overwrite) {
      std::fprintf(stderr, "dvs_sync: %s exists; give -y to replace it\n", out_path.c_str());
      return 2;
    }
  }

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
    if (a.estimate_focal)
      usage_error("--lens fixes the focal length: drop --estimate-focal");
    o.lens = dvs::video::lens_option(a.lens, vr.info.width, vr.info.height);
    std::printf("lens: %s (%s)\n", o.lens->describe().c_str(), a.lens.c_str());
  }
  o.progress = [](const char* what) { std::fprintf(stderr, "dvs_sync: %s ...\n", what); };
  const dvs::video::RecordingSyncResult r = dvs::video::sync_recording(vr, o);
  if (!a.matches_out.empty()) {
    write_match_file(a.matches_out, r.matches);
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
  std::printf("\nresult:\n");
  if (r.image_sequence) {
    std::printf("  image N is frame-log row N%+ld (0-based; 1-based row N%+ld)\n", r.shift,
                r.shift + 1);
  }
  std::printf("  sensor time + %.3f ms = frame time; readout %.3f ms; axes %s (det %+.0f)\n",
              -s.offset_ns / 1e6, s.readout_ns / 1e6,
              orientation_from_camera_map(s.axis_map).c_str(), s.axis_map.determinant());
  if (r.focal_estimated) {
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
  if (a.write_calibration) {
    if (r.reflection) {
      std::fprintf(stderr, "dvs_sync: not writing a calibration with a reflection\n");
      return 1;
    }
    write_calibration(out_path, r.calibration("dvs_sync on " + vr.source.describe() + " with " +
                                              rec.sensor_path));
    std::printf("wrote %s\n", out_path.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dvs_sync: error: %s\n", e.what());
    return 1;
  }
}
