#pragma once

#include "dvs/video/i420_render.hpp"
#include "dvs/video/mesh_render.hpp"
#include "dvs/video/pipeline/frames.hpp"
#include "dvs/video/run_queue.hpp"

namespace dvs::video::pipeline {

// How the renderer writes its frames.
struct RenderFormat {
  bool full_range = false;  // the input's colour range: black is 0, not 16
  bool deep_in = false;     // the input has more than 8 bits per sample (16-bit planes)
  bool deep_out = false;    // the encoder takes 10 bits: an 8-bit input is widened
  bool keep_input = false;  // hand the input on too (the side-by-side video)
};

// Warps each frame's Y plane through its mesh and U and V through the same mesh with its
// vertices halved, black outside the crop, into buffers taken from `pool`.
class RenderStage {
 public:
  RenderStage(cv::Size frame, int mesh_rows, int mesh_cols, const RenderFormat& format,
              FramePool& pool, double& seconds);

  RenderedFrame render(MeshedFrame& r);
  // The render thread. On an error it closes `in`, so that the stage feeding it stops blocking;
  // `out` is closed at the end either way.
  void run(BoundedQueue<MeshedFrame>& in, BoundedQueue<RenderedFrame>& out);

 private:
  RenderFormat format_;
  FramePool& pool_;
  double& seconds_;
  I420Renderer warp_;
  WarpGrid grid_;
};

}  // namespace dvs::video::pipeline
