#pragma once

#include <cstddef>
#include <opencv2/core.hpp>
#include <optional>
#include <span>

#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/video/coarse_flow_input.hpp"
#include "dvs/video/flow_luma.hpp"
#include "dvs/video/optical_flow.hpp"
#include "dvs/video/video_io.hpp"

// Frame pair -> the network's flow input, the one copy that dvs_run (inference) and dvs_train
// (training on decoded videos) share, so that the model trains on the flows it later sees.
namespace dvs::video {

// DIS working size: about `wanted_w` wide, an integer multiple of the model input in each axis
// (flow_input box-averages it down).
cv::Size dis_size(int model_w, int model_h, int wanted_w);

// The log's OIS lens offset in pixels of a `frame_size` video (the log holds it in pixels of its
// own intrinsics); empty when the log has no OIS (no motion is removed then). Keeps a reference
// to `log`.
OisSampler video_ois_sampler(const core::SensorLog& log, cv::Size frame_size);

// The luma format of `reader`'s kI420 frames (its sample bits and range tag).
LumaFormat luma_format_of(const VideoReader& reader);

struct FlowFeatureOptions {
  int model_w = 0, model_h = 0;  // the network's flow input size
  int flow_width = 480;          // DIS working width, rounded by dis_size()
  FlowPreset preset = FlowPreset::kUltrafast;
};

// Streams decoded frames: DIS forward and backward flow between consecutive frames, OIS lens
// motion removed with the frames' row times, then model::flow_input to the network's size
// (without OIS, CoarseFlowInput from DIS's finest level: the same sums, folded).
class FlowFeatures {
 public:
  // `ois` may be empty (no OIS removal).
  FlowFeatures(const FlowFeatureOptions& options, cv::Size frame_size, OisSampler ois);

  std::size_t input_size() const { return static_cast<std::size_t>(4) * model_w_ * model_h_; }
  cv::Size dis_working_size() const { return estimator_.flow_size(); }
  // Pushes the next frame (with its timing). Returns false for the first frame; otherwise writes
  // the [4][h][w] input for (previous frame, this frame) into `out` (input_size() floats).
  bool push(const cv::Mat& frame, const core::FrameTiming& timing, std::span<float> out);
  // The same for a decoded frame in VideoReader's kI420 layout (any depth): DIS sees its luma
  // plane through flow_luma. What dvs_run and dvs_train's video loader both call.
  bool push_i420(const cv::Mat& i420, LumaFormat format, const core::FrameTiming& timing,
                 std::span<float> out);
  // The same from the frame's luma plane alone (any row step), e.g. I420Planes::y.
  bool push_luma(const cv::Mat& y, LumaFormat format, const core::FrameTiming& timing,
                 std::span<float> out);

 private:
  int model_w_, model_h_;
  cv::Size frame_size_;
  OisSampler ois_;
  FlowEstimator estimator_;
  // Without OIS (whose removal needs the working-size flow), the model input is made from DIS's
  // finest level directly.
  std::optional<CoarseFlowInput> coarse_;
  core::FrameTiming prev_timing_;
  FlowPair pair_;
  cv::Mat gray_;
};

}  // namespace dvs::video
