#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dvs/core/sync/match_file.hpp"

namespace dvs::tools {

struct TrackOptions {
  int max_corners = 300;
  double quality = 0.01;
  double min_distance_px = 15.0;
  int window_px = 21;
  int pyramid_levels = 3;
  double max_forward_backward_px = 0.5;  // a track must come back within this
  int border_px = 8;
};

// KLT correspondences between consecutive frame files: corners of frame N
// (goodFeaturesToTrack) tracked into N+1 (pyramidal Lucas-Kanade), kept when tracking back lands
// within max_forward_backward_px. `pattern` holds one %d for the frame number.
// Throws std::runtime_error naming the file when a frame cannot be read.
std::vector<core::MatchRow> track_frame_files(const std::string& pattern, std::int64_t first,
                                              std::int64_t last, const TrackOptions& options);

}  // namespace dvs::tools
