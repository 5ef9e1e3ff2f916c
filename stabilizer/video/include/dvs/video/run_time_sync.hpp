#pragma once

#include <filesystem>

#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/core/sync/time_sync.hpp"
#include "dvs/video/video_io.hpp"

namespace dvs::video {

struct AutoSyncOptions {
  int max_frames = 90;                   // frames tracked from the start of the video
  int max_corners = 200;                 // per frame
  double max_fb_error_px = 0.5;          // forward-backward LK check
  core::TimeNs search_ns = 200'000'000;  // offsets searched: ±this
};

// Estimates the gyro-to-video time offset of `log` (gyro already in the image frame) with the
// core's time sync on KLT tracks of the first frames of `video`: gyro time = frame time +
// result.offset_ns. Throws std::runtime_error when too few points can be tracked.
core::SyncResult estimate_video_time_offset(const VideoSource& video, const core::SensorLog& log,
                                            const AutoSyncOptions& options = {});

}  // namespace dvs::video
