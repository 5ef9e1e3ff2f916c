#include "dvs/video/recording_sync.hpp"

#include "dvs/video/lens_options.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <stdexcept>

namespace dvs::video {
namespace {

cv::Mat to_gray(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

core::SyncProblem with_focal_scale(core::SyncProblem p, double s) {
  p.intrinsics.fx *= s;
  p.intrinsics.fy *= s;
  return p;
}

}  // namespace

void track_corners(const cv::Mat& prev, const cv::Mat& next, const std::vector<cv::Point2f>& a,
                   const TrackOptions& o, std::vector<cv::Point2f>& from,
                   std::vector<cv::Point2f>& to) {
  from.clear();
  to.clear();
  if (a.empty()) {
    return;
  }
  std::vector<cv::Point2f> b, back;
  std::vector<unsigned char> ok_f, ok_b;
  std::vector<float> err;
  const cv::Size win(o.window_px, o.window_px);
  cv::calcOpticalFlowPyrLK(prev, next, a, b, ok_f, err, win, o.pyramid_levels);
  cv::calcOpticalFlowPyrLK(next, prev, b, back, ok_b, err, win, o.pyramid_levels);
  const auto inside = [&](const cv::Point2f& p) {
    return o.border_px < 0 || (p.x >= o.border_px && p.y >= o.border_px &&
                               p.x < prev.cols - o.border_px && p.y < prev.rows - o.border_px);
  };
  for (std::size_t i = 0; i < a.size(); ++i) {
    const cv::Point2f d = back[i] - a[i];
    if (ok_f[i] && ok_b[i] && inside(b[i]) && std::hypot(d.x, d.y) <= o.max_forward_backward_px) {
      from.push_back(a[i]);
      to.push_back(b[i]);
    }
  }
}

std::vector<core::MatchRow> track_features(const VideoSource& source, long first, long last,
                                           const std::vector<long>& numbers,
                                           const TrackOptions& o) {
  VideoReader reader(source);
  std::vector<core::MatchRow> rows;
  cv::Mat frame, prev, next;
  long k = 0;
  const auto number = [&](long i) {
    return numbers.empty() ? i : numbers.at(static_cast<std::size_t>(i));
  };
  while (k <= last && reader.read(frame)) {
    if (k < first) {
      ++k;
      continue;
    }
    next = to_gray(frame);
    if (!prev.empty()) {
      std::vector<cv::Point2f> a;
      cv::goodFeaturesToTrack(prev, a, o.max_corners, o.quality, o.min_distance_px);
      std::vector<cv::Point2f> from, to;
      track_corners(prev, next, a, o, from, to);
      for (std::size_t i = 0; i < from.size(); ++i) {
        rows.push_back({number(k - 1), number(k), from[i].x, from[i].y, to[i].x, to[i].y});
      }
    }
    std::swap(prev, next);
    ++k;
  }
  return rows;
}

core::Calibration RecordingSyncResult::calibration(const std::string& source) const {
  core::Calibration c;
  c.source = source;
  c.axis_map = sync.axis_map;
  c.time_offset_ns = -sync.offset_ns;
  if (sync.readout_ns >= 0) {
    c.readout_ns = sync.readout_ns;
  }
  if (image_sequence) {
    c.frame_index_offset = shift;
  }
  if (focal_estimated) {
    c.intrinsics = intrinsics;
  }
  c.residual_px = sync.median_px;
  return c;
}

namespace {

// Frames the gyro does not reach give a meaningless fit: the frames to track must lie inside
// the log (as logged, before any offset), else the error names the frames it does cover.
void check_gyro_covers(const core::Recording& rec, long first, long last) {
  const auto& f = rec.log.frames;
  const core::TimeNs g0 = rec.log.gyro.front().t_ns, g1 = rec.log.gyro.back().t_ns;
  const auto inside = [&](long k) {
    const auto& t = f[static_cast<std::size_t>(k)];
    return t.t_start_ns >= g0 && t.t_start_ns + std::abs(t.readout_ns) <= g1;
  };
  if (inside(first) && inside(last)) {
    return;
  }
  long lo = 0;
  while (lo < static_cast<long>(f.size()) && !inside(lo)) {
    ++lo;
  }
  long hi = static_cast<long>(f.size()) - 1;
  while (hi >= lo && !inside(hi)) {
    --hi;
  }
  char span[160];
  std::snprintf(span, sizeof span,
                "frames %ld..%ld (%.3f .. %.3f s) reach outside the gyro log "
                "(%.3f .. %.3f s)",
                first, last,
                static_cast<double>(f[static_cast<std::size_t>(first)].t_start_ns) / 1e9,
                static_cast<double>(f[static_cast<std::size_t>(last)].t_start_ns) / 1e9,
                static_cast<double>(g0) / 1e9, static_cast<double>(g1) / 1e9);
  throw std::invalid_argument(rec.sensor_path + ": " + span +
                              (hi > lo
                                   ? "; it covers frames " + std::to_string(lo) + ".." +
                                         std::to_string(hi) + ": choose --first/--last inside them"
                                   : std::string("; it covers no two frames")));
}

// Golden section on log(scale) of the median residual, at the fitted offset, readout and map;
// then the offset and readout are fitted again at that focal length. Updates `out`.
void fit_focal_length(const core::SyncProblem& best_problem, const RecordingSyncOptions& o,
                      RecordingSyncResult& out) {
  if (o.progress) {
    o.progress("fitting the focal length");
  }
  core::SyncOptions fixed = o.sync;
  fixed.axis_search = core::AxisSearch::kFixed;
  fixed.axis_map = out.sync.axis_map;
  double lo = std::log(o.focal_min_scale);
  double hi = std::log(o.focal_max_scale);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  const auto cost = [&](double ls) {
    return core::median_of(core::sync_residuals(with_focal_scale(best_problem, std::exp(ls)),
                                                out.sync.offset_ns, out.sync.readout_ns,
                                                out.sync.axis_map));
  };
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = cost(x1), f2 = cost(x2);
  while (hi - lo > 1e-4) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = cost(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = cost(x2);
    }
  }
  const double scale = std::exp(0.5 * (lo + hi));
  const core::SyncProblem scaled = with_focal_scale(best_problem, scale);
  fixed.readout_ns = out.sync.readout_ns;
  const core::SyncResult again = core::estimate_time_sync(scaled, fixed);
  const double initial = out.sync.median_px_initial;
  out.sync.offset_ns = again.offset_ns;
  out.sync.readout_ns = again.readout_ns;
  out.sync.median_px = again.median_px;
  out.sync.cost = again.cost;
  out.sync.median_px_initial = initial;
  out.intrinsics = scaled.intrinsics;
  out.focal_estimated = true;
}

}  // namespace

RecordingSyncResult sync_recording(const VideoRecording& vr, const RecordingSyncOptions& o) {
  const core::Recording& rec = vr.recording;
  RecordingSyncResult out;
  out.image_sequence = !rec.frame_numbers.empty() && !rec.frame_table.empty();
  const long frames = static_cast<long>(rec.log.frames.size());
  if (o.first < 0 || o.first >= frames || o.last >= frames) {
    throw std::invalid_argument(rec.sensor_path + ": frames " + std::to_string(o.first) + ".." +
                                (o.last < 0 ? std::string("") : std::to_string(o.last)) +
                                " asked for; the recording has " + std::to_string(frames) +
                                " frames (0.." + std::to_string(frames - 1) + ")");
  }
  const long first = o.first;
  const long last = o.last < 0 ? std::min(frames - 1, first + 150) : o.last;
  if (last <= first) {
    throw std::runtime_error(rec.sensor_path + ": need at least two frames to sync (frames " +
                             std::to_string(first) + ".." + std::to_string(last) + ")");
  }
  check_gyro_covers(rec, first, last);
  if (o.progress) {
    o.progress("tracking features");
  }
  out.matches =
      !o.matches.empty()
          ? o.matches
          : track_features(vr.source, first, last,
                           out.image_sequence ? rec.frame_numbers : std::vector<long>{}, o.tracks);
  if (out.matches.empty()) {
    throw std::runtime_error(vr.source.describe() + ": no features could be tracked");
  }
  // The frames the match numbers refer to, and the pairings to try.
  core::SensorLog table = rec.log;
  std::vector<core::MatchRow> fitted = out.matches;
  if (o.lens) {
    if (o.estimate_focal) {
      throw std::invalid_argument("--lens fixes the focal length: it cannot be estimated too");
    }
    int lost = 0;
    for (auto& m : fitted) {
      lost += undistort_to_pinhole(*o.lens, m.xa, m.ya);
      lost += undistort_to_pinhole(*o.lens, m.xb, m.yb);
    }
    table.intrinsics = o.lens->intrinsics();
    if (lost > 0 && o.progress) {
      o.progress("some tracked points lie outside the lens's field and were kept as they are");
    }
  }
  std::vector<long> shifts{0};
  if (out.image_sequence) {
    table.frames = rec.frame_table;
    shifts.clear();
    for (long s = o.shift_lo; s <= o.shift_hi; ++s) {
      shifts.push_back(s);
    }
  }
  const core::TimeNs gyro_end = rec.log.gyro.back().t_ns;
  const core::TimeNs gyro_begin = rec.log.gyro.front().t_ns;
  bool set = false;
  core::SyncProblem best_problem;
  for (const long s : shifts) {
    core::SyncProblem p = core::make_sync_problem(table, fitted, s);
    if (p.pairs.empty()) {
      continue;
    }
    if (o.lens) {
      // The undistorted points keep their tracked rows' read times (the same pairs and points
      // in the same order: the problem's layout depends on the frame numbers only).
      const core::SyncProblem raw = core::make_sync_problem(table, out.matches, s);
      for (std::size_t i = 0; i < p.pairs.size(); ++i) {
        for (std::size_t j = 0; j < p.pairs[i].points.size(); ++j) {
          p.pairs[i].points[j].read_row_a = raw.pairs[i].points[j].a.y();
          p.pairs[i].points[j].read_row_b = raw.pairs[i].points[j].b.y();
        }
      }
    }
    // Frames the gyro does not reach give meaningless fits: a pairing with fewer than half of its
    // pairs inside the log is skipped.
    std::size_t inside = 0;
    for (const auto& pair : p.pairs) {
      const auto& fa = p.frames[pair.frame_a];
      const auto& fb = p.frames[pair.frame_b];
      inside += fa.t_start_ns >= gyro_begin && fb.t_start_ns + std::abs(fb.readout_ns) <= gyro_end;
    }
    if (2 * inside < p.pairs.size()) {
      continue;
    }
    if (o.progress) {
      o.progress("fitting offset, readout and axes");
    }
    const core::SyncResult r = core::estimate_time_sync(p, o.sync);
    out.per_shift.push_back({s, r});
    // Shared clock (the usual case): the pairing needing the smallest offset.
    if (!set || std::llabs(r.offset_ns) < std::llabs(out.sync.offset_ns)) {
      out.sync = r;
      out.shift = s;
      best_problem = p;
      set = true;
    }
  }
  if (!set) {
    throw std::runtime_error(
        rec.sensor_path + ": no tracked frame pair falls inside the sensor log (the gyro covers " +
        std::to_string(gyro_begin / 1e9) + " .. " + std::to_string(gyro_end / 1e9) + " s)");
  }
  out.intrinsics = best_problem.intrinsics;
  out.focal_px_initial = best_problem.intrinsics.fx;
  out.median_px_initial_focal = out.sync.median_px;
  if (o.estimate_focal) {
    fit_focal_length(best_problem, o, out);
  }
  out.reflection = out.sync.axis_map.determinant() < 0;
  return out;
}

}  // namespace dvs::video
