#pragma once

#include <chrono>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "dvs/video/i420_planes.hpp"

// What travels between dvs_run's stages (docs/architecture.md, the run pipeline): decoder ->
// stabilize -> renderer -> encoder, each hop through a BoundedQueue when threaded.
namespace dvs::video::pipeline {

// A decoded frame stays in the decoder's buffers (I420Planes holds a reference) until rendered.
struct DecodedFrame {
  I420Planes frame;
  std::int64_t pts_ns = 0;
};

// A decoded frame with its inverse mesh (vertex positions in the input frame, row-major).
struct MeshedFrame {
  I420Planes in;
  std::vector<float> x, y;
  std::int64_t pts_ns = 0;
};

// A rendered frame; `in` is kept only for the side-by-side video.
struct RenderedFrame {
  cv::Mat out;
  I420Planes in;
  std::int64_t pts_ns = 0;
};

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace dvs::video::pipeline
