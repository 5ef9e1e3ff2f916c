// dvs_sync: gyro-to-video time sync of a phone capture from tracked features.
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sensors/phone_capture.hpp"
#include "dvs/core/sync/match_file.hpp"
#include "dvs/core/sync/time_sync.hpp"
#include "feature_tracks.hpp"

namespace {

constexpr const char* kHelp =
    R"(dvs_sync - estimate the gyro-to-video clock offset, readout time and axis map
of a phone capture (gyro.txt wx,wy,wz,t s; framestamp.txt frame start s; JPEG frames) from
KLT-tracked features between consecutive frames.

usage: dvs_sync --capture DIR --first N --last M [options]

  --capture DIR        folder with gyro.txt and framestamp.txt
  --frames PATTERN     frame files, one %d for the number (default DIR/frames/RE_frame-%d.jpg)
  --first N --last M   frame numbers to track (consecutive pairs N..M)
  --matches-in FILE    read correspondences (dvs-matches,1) instead of tracking
  --matches-out FILE   write the tracked correspondences
  --shifts A:B         frame-file-to-row hypotheses: file N <-> 0-based row N+s, s in A..B
                       (default -2:2)
  --offset-range-ms R  coarse offset search within +-R ms (default 250)
  --step-ms S          coarse step (default 1)
  --readout-ms T       readout to start from / to use (default 33.312)
  --fixed-readout      do not estimate the readout
  --axes WHICH         proper (24 rotations), all (48, default) or an orientation like YxZ
  --trim F             fraction of smallest residuals in the cost (default 0.9)
  --huber PX           Huber threshold in px (default 2)
  --max-corners N      corners per frame (default 300)
  --focal-scale K      multiply fx, fy of the capture's intrinsics by K (default 1)
  --help               this text

Output: medians of |gyro-predicted - tracked| in px before and after sync, the estimates, and
one line per row-mapping hypothesis.
)";

struct Args {
  std::string capture, frames, matches_in, matches_out, axes = "all";
  long long first = -1, last = -1;
  int shift_lo = -2, shift_hi = 2;
  double range_ms = 250, step_ms = 1, readout_ms = 33.312, trim = 0.9, huber = 2;
  bool fixed_readout = false;
  int max_corners = 300;
  double focal_scale = 1.0;
};

[[noreturn]] void usage_error(const std::string& msg) {
  std::fprintf(stderr, "dvs_sync: %s (see --help)\n", msg.c_str());
  std::exit(2);
}

double number(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(d)) {
    usage_error(flag + " expects a number, got '" + v + "'");
  }
  return d;
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    if (f == "--help" || f == "-h") {
      std::fputs(kHelp, stdout);
      std::exit(0);
    }
    if (f == "--fixed-readout") {
      a.fixed_readout = true;
      continue;
    }
    if (i + 1 >= argc) {
      usage_error("missing value after " + f);
    }
    const std::string v = argv[++i];
    if (f == "--capture") {
      a.capture = v;
    } else if (f == "--frames") {
      a.frames = v;
    } else if (f == "--first") {
      a.first = std::llround(number(f, v));
    } else if (f == "--last") {
      a.last = std::llround(number(f, v));
    } else if (f == "--matches-in") {
      a.matches_in = v;
    } else if (f == "--matches-out") {
      a.matches_out = v;
    } else if (f == "--shifts") {
      const auto colon = v.find(':');
      if (colon == std::string::npos) {
        usage_error("--shifts expects A:B");
      }
      a.shift_lo = static_cast<int>(number(f, v.substr(0, colon)));
      a.shift_hi = static_cast<int>(number(f, v.substr(colon + 1)));
    } else if (f == "--offset-range-ms") {
      a.range_ms = number(f, v);
    } else if (f == "--step-ms") {
      a.step_ms = number(f, v);
    } else if (f == "--readout-ms") {
      a.readout_ms = number(f, v);
    } else if (f == "--axes") {
      a.axes = v;
    } else if (f == "--trim") {
      a.trim = number(f, v);
    } else if (f == "--huber") {
      a.huber = number(f, v);
    } else if (f == "--focal-scale") {
      a.focal_scale = number(f, v);
    } else if (f == "--max-corners") {
      a.max_corners = static_cast<int>(number(f, v));
    } else {
      usage_error("unknown option " + f);
    }
  }
  if (a.capture.empty()) {
    usage_error("--capture is required");
  }
  if (a.matches_in.empty() && (a.first < 0 || a.last <= a.first)) {
    usage_error("--first N --last M with M > N are required unless --matches-in is given");
  }
  if (!(a.focal_scale > 0)) {
    usage_error("--focal-scale must be > 0");
  }
  if (a.step_ms <= 0 || a.range_ms < 0 || a.shift_hi < a.shift_lo) {
    usage_error("--step-ms must be > 0, --offset-range-ms >= 0 and --shifts A:B with A <= B");
  }
  if (a.frames.empty()) {
    a.frames = a.capture + "/frames/RE_frame-%d.jpg";
  }
  return a;
}

dvs::core::TimeNs ms_to_ns(double ms) {
  return std::llround(ms * 1e6);
}

int run(const Args& a) {
  using namespace dvs::core;
  PhoneCaptureOptions cap;
  cap.limits.gap_policy = GapPolicy::kWarn;  // the capture has one 235 ms gyro gap at +70 s
  cap.readout_ns = ms_to_ns(a.readout_ms);
  cap.intrinsics.fx *= a.focal_scale;
  cap.intrinsics.fy *= a.focal_scale;
  SensorWarnings warnings;
  const SensorLog log = read_phone_capture(a.capture, cap, &warnings);
  for (const auto& w : warnings) {
    std::printf("warning: %s\n", w.to_string().c_str());
  }
  std::printf("capture: %zu gyro samples, %zu frame times\n", log.gyro.size(), log.frames.size());

  std::vector<MatchRow> rows;
  if (!a.matches_in.empty()) {
    rows = read_match_file(a.matches_in);
  } else {
    dvs::tools::TrackOptions t;
    t.max_corners = a.max_corners;
    rows = dvs::tools::track_frame_files(a.frames, a.first, a.last, t);
  }
  if (!a.matches_out.empty()) {
    write_match_file(a.matches_out, rows);
  }
  std::printf("correspondences: %zu\n", rows.size());

  SyncOptions o;
  o.offset_min_ns = -ms_to_ns(a.range_ms);
  o.offset_max_ns = ms_to_ns(a.range_ms);
  o.coarse_step_ns = ms_to_ns(a.step_ms);
  o.readout_ns = ms_to_ns(a.readout_ms);
  o.estimate_readout = !a.fixed_readout;
  o.readout_max_ns = 50'000'000;
  o.trim_fraction = a.trim;
  o.huber_px = a.huber;
  if (a.axes == "all") {
    o.axis_search = AxisSearch::kAll48;
  } else if (a.axes == "proper") {
    o.axis_search = AxisSearch::kProper24;
  } else {
    o.axis_search = AxisSearch::kFixed;
    o.axis_map = camera_map_from_orientation(a.axes);
  }

  const SyncProblem p0 = make_sync_problem(log, rows, 0);
  std::printf("\nbefore sync (file N = 0-based row N, offset 0, readout %.3f ms):\n", a.readout_ms);
  double best_before = 1e300;
  std::string best_before_map;
  for (const auto& m : all_axis_maps()) {
    const double med = median_of(sync_residuals(p0, 0, o.readout_ns, m));
    if (med < best_before) {
      best_before = med;
      best_before_map = orientation_from_camera_map(m);
    }
  }
  std::printf("  median px, identity axis map XYZ:       %.3f\n",
              median_of(sync_residuals(p0, 0, o.readout_ns, Eigen::Matrix3d::Identity())));
  std::printf("  median px, README hint (image x = gyro y) YXZ: %.3f\n",
              median_of(sync_residuals(p0, 0, o.readout_ns, camera_map_from_orientation("YXZ"))));
  std::printf("  median px, best of the 48 maps (%s):   %.3f\n", best_before_map.c_str(),
              best_before);

  std::printf("\nsync per row hypothesis (file N <-> 0-based row N+s):\n");
  std::printf("  %5s %12s %11s %6s %10s %10s %8s\n", "s", "offset_ms", "readout_ms", "axes",
              "median_px", "initial_px", "still_px");
  struct Best {
    int shift = 0;
    SyncResult r;
    bool set = false;
  } best;
  for (int s = a.shift_lo; s <= a.shift_hi; ++s) {
    const SyncProblem p = make_sync_problem(log, rows, s);
    if (p.pairs.empty()) {
      continue;
    }
    const SyncResult r = estimate_time_sync(p, o);
    std::printf("  %5d %12.3f %11.3f %6s %10.3f %10.3f %8.3f\n", s, r.offset_ns / 1e6,
                r.readout_ns / 1e6, orientation_from_camera_map(r.axis_map).c_str(), r.median_px,
                r.median_px_initial, r.median_px_no_rotation);
    // Same clock by the README: the mapping is the one needing the smallest offset.
    if (!best.set || std::llabs(r.offset_ns) < std::llabs(best.r.offset_ns)) {
      best = {s, r, true};
    }
  }
  if (!best.set) {
    std::fprintf(stderr, "dvs_sync: no frame pair maps into framestamp.txt\n");
    return 1;
  }
  const SyncResult& r = best.r;
  if (r.axis_map_costs.size() > 1) {
    // The runners-up show how clearly the map is determined.
    const auto maps = all_axis_maps();
    std::vector<std::size_t> order(r.axis_map_costs.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      order[i] = i;
    }
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return r.axis_map_costs[x] < r.axis_map_costs[y];
    });
    std::printf("\nbest axis maps at s=%d (coarse cost):", best.shift);
    for (std::size_t k = 0; k < std::min<std::size_t>(5, order.size()); ++k) {
      std::printf(" %s %.3f", orientation_from_camera_map(maps[order[k]]).c_str(),
                  r.axis_map_costs[order[k]]);
    }
    std::printf("\n");
  }
  std::printf(
      "\nresult: frame file N starts at framestamp.txt 0-based row N%+d (1-based row N%+d)\n",
      best.shift, best.shift + 1);
  std::printf("  gyro time = frame time %+.3f ms; readout %.3f ms; axis map %s (det %+.0f)\n",
              r.offset_ns / 1e6, r.readout_ns / 1e6,
              orientation_from_camera_map(r.axis_map).c_str(), r.axis_map.determinant());
  std::printf("  median px: no rotation %.3f, before sync %.3f, after sync %.3f (%zu points)\n",
              r.median_px_no_rotation, r.median_px_initial, r.median_px, r.points_used);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dvs_sync: %s\n", e.what());
    return 1;
  }
}
