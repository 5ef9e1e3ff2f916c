#pragma once

#include <string>
#include <vector>

#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/core/training/flow_cache.hpp"

// The network's flow inputs for a whole decoded video, computed exactly as dvs_run computes them
// at inference (dvs::video::FlowFeatures), and cached.
namespace dvs::video::training {

struct VideoFlowOptions {
  int w = 0, h = 0;                  // the network's flow input size
  int dis_width = 480;               // DIS working width (dvs_run's --flow-width)
  std::string preset = "ultrafast";  // DIS preset (dvs_run's --flow-preset)
  std::string cache_dir;             // empty: no cache
  bool verbose = true;               // cache hit/miss, timing and progress lines on stdout
  // Part of the cache key (core::training::kFlowInputVersion); another value only in tests.
  int flow_input_version = core::training::kFlowInputVersion;
};

struct VideoFlowResult {
  // flows[k] (k >= 1): input for frames (k-1, k); flows[0] is empty. One per log frame.
  std::vector<std::vector<float>> flows;
  bool cache_hit = false;
  double seconds = 0.0;  // computing, or reading the cache
};

// `log` times the video's frames (its frame count must equal the video's: a clear error names
// both otherwise) and gives the OIS that is removed from the flows (scaled by its intrinsics to
// the video's size). The cache key holds the flow input version, the video's identity
// (input_identity), the flow size, the DIS preset and width, and a hash of the frame timings and
// OIS samples.
VideoFlowResult video_flow_inputs(const std::string& video, const core::SensorLog& log,
                                  const VideoFlowOptions& options);

}  // namespace dvs::video::training
