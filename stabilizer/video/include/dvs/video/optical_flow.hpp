#pragma once

#include <Eigen/Core>
#include <functional>
#include <opencv2/core.hpp>
#include <string>

#include "dvs/core/sensors/sensor_log.hpp"

namespace cv {
class DISOpticalFlow;
}

namespace dvs::video {

enum class FlowPreset { kUltrafast, kFast, kMedium };

// Parses "ultrafast", "fast" or "medium" (case-insensitive); throws std::invalid_argument.
FlowPreset parse_flow_preset(const std::string& name);

// Dense flow between two frames at the flow resolution, CV_32FC2, in pixels of that resolution:
// pixel (x, y) of the first frame moves to (x + u, y + v) in the second.
struct FlowPair {
  cv::Mat forward;   // prev -> next
  cv::Mat backward;  // next -> prev
};

// DIS optical flow (OpenCV) at a fixed working resolution (480x270 by default), forward and
// backward. Frames of any size are converted to gray and resized once; the gray image of the
// latest frame is kept so that a stream of frames costs one conversion per frame.
//
// DIS works from its finest scale up (1/4 of the working size for the ultrafast and fast presets,
// 1/2 for medium) and only scales the flow up to the working size at the end, yet it builds and
// fills buffers at the working size for every call. Where the two agree bit for bit (the finest
// level's image is an area resize of the input; the level count follows from the size; see
// optical_flow.cpp), the estimator hands DIS that finest image directly with a finest scale of 0
// and scales the flow up itself: the same flow, at about half the cost.
class FlowEstimator {
 public:
  explicit FlowEstimator(cv::Size flow_size = {480, 270},
                         FlowPreset preset = FlowPreset::kUltrafast);
  ~FlowEstimator();
  FlowEstimator(const FlowEstimator&) = delete;
  FlowEstimator& operator=(const FlowEstimator&) = delete;

  cv::Size flow_size() const { return flow_size_; }
  // Flow between two arbitrary frames (BGR or gray, 8-bit). Restarts the push() stream.
  FlowPair compute(const cv::Mat& prev, const cv::Mat& next);
  // Streaming form: returns false for the first frame, then the flow between the previous frame
  // pushed and this one. `out`'s buffers are written in place when their size fits: clone a flow
  // to keep it past the next push.
  bool push(const cv::Mat& frame, FlowPair& out);

  // How many halvings below the working size DIS's finest level is here (0: DIS runs at the
  // working size and no coarser flow exists), and that level's size.
  int finest_shift() const { return finest_shift_; }
  cv::Size finest_size() const { return finest_size_; }
  // With true (and finest_shift() > 0), compute() and push() hand out each flow at the finest
  // level in that level's pixels, before DIS's last step (x 2^shift, bilinear to the working
  // size): for a caller that folds that step into its own (CoarseFlowInput).
  void keep_finest_level(bool keep) { keep_finest_ = keep && finest_shift_ > 0; }

 private:
  void to_flow_gray(const cv::Mat& frame, cv::Mat& gray) const;
  void run(FlowPair& out);

  void calc(const cv::Mat& from, const cv::Mat& to, cv::Mat& flow);

  cv::Size flow_size_;
  cv::Ptr<cv::DISOpticalFlow> dis_;
  int finest_shift_ = 0;  // > 0: DIS runs on the finest level's image, this many halvings down
  cv::Size finest_size_;
  cv::Mat gray_prev_;
  cv::Mat gray_next_;
  cv::Mat finest_prev_;
  cv::Mat finest_next_;
  cv::Mat finest_flow_;
  bool have_prev_ = false;
  bool keep_finest_ = false;
};

// Lens (OIS) offset in pixels of the full frame at a time on the gyro clock (x right, y down).
using OisSampler = std::function<Eigen::Vector2d(core::TimeNs)>;

// Removes the OIS lens motion from a flow field computed between frame `from` and frame `to`
// (both full-frame size `frame_size`; the flow is at its own, smaller, resolution). A pixel at row
// y0 of `from` was read at t(y0) and lands at row y1 = y0 + v of `to`, read at t(y1); the lens
// moved the image by O(t(y1)) - O(t(y0)) in between, which is subtracted (scaled to flow pixels).
// For the backward flow, pass the frames swapped.
void remove_ois_motion(cv::Mat& flow, const core::FrameTiming& from, const core::FrameTiming& to,
                       cv::Size frame_size, const OisSampler& ois);

}  // namespace dvs::video
