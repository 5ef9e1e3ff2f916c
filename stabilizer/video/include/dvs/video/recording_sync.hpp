#pragma once

#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/recording/calibration.hpp"
#include "dvs/core/sync/match_file.hpp"
#include "dvs/core/sync/time_sync.hpp"
#include "dvs/video/video_recording.hpp"

// Time sync of any recording (a video or an image sequence with any supported log): features
// tracked in the frames, then the core's estimate_time_sync for the clock offset, the readout and
// the axis map, optionally the focal length, written out as a calibration file.
namespace dvs::video {

struct TrackOptions {
  int max_corners = 300;
  double quality = 0.01;
  double min_distance_px = 15.0;
  int window_px = 21;
  int pyramid_levels = 3;
  double max_forward_backward_px = 0.5;  // a track must come back within this
  int border_px = 8;                     // negative: no border check
};

// The corners of `prev` tracked into `next` (pyramidal Lucas-Kanade), kept when tracking back
// lands within max_forward_backward_px and, with border_px >= 0, at least that far inside `next`.
// Gives the kept pairs in `from` and `to`.
void track_corners(const cv::Mat& prev_gray, const cv::Mat& next_gray,
                   const std::vector<cv::Point2f>& corners, const TrackOptions& options,
                   std::vector<cv::Point2f>& from, std::vector<cv::Point2f>& to);

// KLT correspondences between consecutive frames first..last (indices into the source): corners
// of frame k (goodFeaturesToTrack) tracked into k+1 (pyramidal Lucas-Kanade), kept when tracking
// back lands within max_forward_backward_px. Rows carry numbers[k] as the frame number (k itself
// when `numbers` is empty). Throws VideoError when a frame cannot be read.
std::vector<core::MatchRow> track_features(const VideoSource& source, long first, long last,
                                           const std::vector<long>& numbers,
                                           const TrackOptions& options = {});

struct RecordingSyncOptions {
  core::SyncOptions sync = [] {
    core::SyncOptions o;
    o.axis_search = core::AxisSearch::kProper24;  // physical rates: a reflection is a bug
    o.estimate_readout = true;
    return o;
  }();
  long first = 0;
  // Frames to track: within the recording and inside the gyro log (std::invalid_argument otherwise,
  // naming the frames the gyro covers).
  long last = -1;  // -1: first + 150, or the last frame
  // Image sequences with a frame table: file N <-> 0-based row N + s for s in shift_lo..shift_hi.
  int shift_lo = -2;
  int shift_hi = 2;
  bool estimate_focal = false;
  // The camera's lens at the video's size (lens_option): tracked points are moved to where the
  // pinhole of the same K would see their rays before the fit, and that K is the intrinsics;
  // each point keeps its tracked row's read time. Not with estimate_focal.
  std::optional<core::LensModel> lens;
  double focal_min_scale = 0.5;  // of the recording's focal length
  double focal_max_scale = 2.0;
  TrackOptions tracks;
  std::vector<core::MatchRow> matches;  // when given, nothing is tracked
  std::function<void(const char*)> progress;
};

struct ShiftResult {
  long shift = 0;
  core::SyncResult sync;
};

struct RecordingSyncResult {
  core::SyncResult sync;  // the chosen pairing's
  bool image_sequence = false;
  long shift = 0;  // file N <-> row N + shift (image sequences)
  std::vector<ShiftResult> per_shift;
  core::Intrinsics intrinsics;  // used (estimated when focal_estimated)
  bool focal_estimated = false;
  double focal_px_initial = 0.0;
  double median_px_initial_focal = 0.0;  // after sync, at the initial focal length
  std::vector<core::MatchRow> matches;
  bool reflection = false;  // the best map is a reflection: a sign convention is wrong
  // time_offset_ns = -offset (added to sensor times), readout, axis map, frame_index_offset,
  // intrinsics when estimated, residual.
  core::Calibration calibration(const std::string& source) const;
};

// The recording must have been opened without a calibration (its times, readout and axes as the
// log has them); throws std::runtime_error when there is nothing to track or no pair maps to the
// log.
RecordingSyncResult sync_recording(const VideoRecording& recording,
                                   const RecordingSyncOptions& options = {});

}  // namespace dvs::video
