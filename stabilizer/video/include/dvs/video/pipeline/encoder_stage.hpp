#pragma once

#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/video/pipeline/frames.hpp"
#include "dvs/video/pipeline/side_outputs.hpp"
#include "dvs/video/run_pipeline.hpp"
#include "dvs/video/run_queue.hpp"
#include "dvs/video/video_io.hpp"

namespace dvs::video::pipeline {

// The encoder's options for a run over frames [first_frame, last_frame) of the log: the
// decoder's 4:2:0 planes at 10 bits where the input has them, the input's other streams, and
// for a part of the input the output's timeline starting at its first frame.
EncodeOptions encode_options(const VideoSource& input, const core::SensorLog& log,
                             const RunOptions& options, bool deep_in, long last_frame);

// Writes each rendered frame with its timestamp, and the side by side of it, then gives the
// frame's buffer back to the renderer's pool.
class EncoderStage {
 public:
  EncoderStage(VideoWriter& writer, SideBySideOutput& side_by_side, FramePool& pool,
               double& seconds)
      : writer_(writer), side_by_side_(side_by_side), pool_(pool), seconds_(seconds) {}

  void encode(RenderedFrame& e);
  // The encode thread. On an error it closes `in` and `upstream` (the renderer's input), so
  // that the stages before it stop blocking.
  void run(BoundedQueue<RenderedFrame>& in, BoundedQueue<MeshedFrame>& upstream);

 private:
  VideoWriter& writer_;
  SideBySideOutput& side_by_side_;
  FramePool& pool_;
  double& seconds_;
};

}  // namespace dvs::video::pipeline
