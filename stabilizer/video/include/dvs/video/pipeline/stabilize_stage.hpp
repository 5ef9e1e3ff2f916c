#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/video/flow_features.hpp"
#include "dvs/video/pipeline/frames.hpp"
#include "dvs/video/pipeline/sensor_feed.hpp"
#include "dvs/video/run_pipeline.hpp"

namespace dvs::video::pipeline {

// The online stabilizer's options for a run: intrinsics (or lens) at the video's size, the mesh,
// the crop limit, and rings and a frame bound sized for the way the sensors are fed.
core::online::OnlineOptions online_options(const core::SensorLog& log, const RunOptions& options,
                                           cv::Size frame,
                                           const core::online::VirtualPosePredictor& predictor);
// Whether the samples go in a look-ahead before their frame (RunOptions::feed_sensors_early).
bool feeds_sensors_early(const RunOptions& options);

// Flow + online stabilizer + sensor feed: takes decoded frames in order, holds those waiting
// for their look-ahead, and hands each one on with its inverse mesh. Records the paths, the
// counters and the flow / model / mesh times into `result`.
class StabilizeStage {
 public:
  using Sink = std::function<void(MeshedFrame&&)>;

  StabilizeStage(const core::SensorLog& log, const RunOptions& options, cv::Size frame,
                 LumaFormat luma, std::unique_ptr<core::online::VirtualPosePredictor> predictor,
                 RunResult& result);

  // Frame first_frame, then each next one: its flow, the samples up to its time, then every
  // frame ready into `sink`.
  void push(DecodedFrame&& f, const Sink& sink);
  // After the last frame: the rest of the look-ahead, then every frame left into `sink`.
  void finish(const Sink& sink);

 private:
  void drain(const Sink& sink);
  std::optional<core::online::FrameOutput> timed_pop();

  const core::SensorLog& log_;
  RunResult& result_;
  LumaFormat luma_;
  long first_frame_;
  long k_;  // the log's frame of the next push
  SensorFeed feed_;
  std::optional<core::online::OnlineStabilizer> stab_;
  core::TimeNs feed_early_ns_ = 0;
  std::optional<FlowFeatures> flow_est_;
  std::vector<float> flow_in_;
  std::deque<DecodedFrame> waiting_;  // decoded frames whose mesh is not out yet
};

}  // namespace dvs::video::pipeline
