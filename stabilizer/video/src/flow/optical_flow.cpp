#include "dvs/video/optical_flow.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <stdexcept>
#include <vector>

namespace dvs::video {

FlowPreset parse_flow_preset(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "ultrafast") {
    return FlowPreset::kUltrafast;
  }
  if (lower == "fast") {
    return FlowPreset::kFast;
  }
  if (lower == "medium") {
    return FlowPreset::kMedium;
  }
  throw std::invalid_argument("unknown flow preset '" + name +
                              "' (expected ultrafast, fast or medium)");
}

namespace {
int to_cv_preset(FlowPreset preset) {
  switch (preset) {
    case FlowPreset::kUltrafast:
      return cv::DISOpticalFlow::PRESET_ULTRAFAST;
    case FlowPreset::kFast:
      return cv::DISOpticalFlow::PRESET_FAST;
    case FlowPreset::kMedium:
      return cv::DISOpticalFlow::PRESET_MEDIUM;
  }
  return cv::DISOpticalFlow::PRESET_ULTRAFAST;
}

// The coarsest pyramid level DIS (OpenCV 4.x, dis_flow.cpp) picks for an image: enough levels
// for motions of a quarter of the width, none smaller than a patch.
int dis_coarsest_scale(cv::Size s, int patch_size) {
  return std::min(
      static_cast<int>(std::log(std::max(s.width, s.height) / (4.0 * patch_size)) / std::log(2.0) +
                       0.5),
      static_cast<int>(std::log(std::min(s.width, s.height) / patch_size) / std::log(2.0)));
}

}  // namespace

FlowEstimator::FlowEstimator(cv::Size flow_size, FlowPreset preset)
    : flow_size_(flow_size), dis_(cv::DISOpticalFlow::create(to_cv_preset(preset))) {
  if (flow_size.width < 16 || flow_size.height < 16) {
    throw std::invalid_argument("flow size must be at least 16x16, got " +
                                std::to_string(flow_size.width) + "x" +
                                std::to_string(flow_size.height));
  }
  // DIS at scale s works on resize(input, input / 2^s, INTER_AREA) and builds the coarser levels
  // from it; the same run from that image at scale 0 is bit for bit the same flow, if it has the
  // same levels above it (DIS otherwise changes its patch size and scales to fit).
  const int shift = dis_->getFinestScale();
  const cv::Size finest(flow_size.width >> shift, flow_size.height >> shift);
  const int patch = dis_->getPatchSize();
  const int coarsest = dis_coarsest_scale(flow_size, patch);
  if (shift > 0 && coarsest >= shift && finest.width > 0 && finest.height > 0 &&
      dis_coarsest_scale(finest, patch) == coarsest - shift) {
    finest_shift_ = shift;
    finest_size_ = finest;
    dis_->setFinestScale(0);
  }
}

FlowEstimator::~FlowEstimator() = default;

void FlowEstimator::to_flow_gray(const cv::Mat& frame, cv::Mat& gray) const {
  if (frame.empty() || frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3)) {
    throw std::invalid_argument("optical flow needs an 8-bit gray or BGR frame");
  }
  cv::Mat small;
  const cv::Mat* src = &frame;
  if (frame.size() != flow_size_) {
    cv::resize(frame, small, flow_size_, 0, 0, cv::INTER_AREA);
    src = &small;
  }
  if (src->channels() == 3) {
    cv::cvtColor(*src, gray, cv::COLOR_BGR2GRAY);
  } else {
    src->copyTo(gray);
  }
}

void FlowEstimator::calc(const cv::Mat& from, const cv::Mat& to, cv::Mat& flow) {
  // DIS uses a passed-in flow as the initial guess unless it is empty; start fresh each time.
  // (`flow` itself is only written when DIS runs at the finest scale: its buffer is reused.)
  // Without a finer level, or when the caller takes the finest level's flow, DIS's output is it.
  if (finest_shift_ == 0 || keep_finest_) {
    flow.release();
    dis_->calc(from, to, flow);
    return;
  }
  finest_flow_.release();
  dis_->calc(from, to, finest_flow_);
  // What DIS does after its finest scale: the flow in that level's pixels, scaled to the working
  // size's pixels (a power of two: exact), then bilinearly to the working size.
  cv::resize(finest_flow_ * static_cast<double>(1 << finest_shift_), flow, flow_size_, 0, 0,
             cv::INTER_LINEAR);
}

void FlowEstimator::run(FlowPair& out) {
  if (finest_shift_ == 0) {
    calc(gray_prev_, gray_next_, out.forward);
    calc(gray_next_, gray_prev_, out.backward);
    return;
  }
  // The finest level's image of each frame, as DIS would make it (the previous frame's is kept
  // from its push, like its gray image).
  if (finest_prev_.empty()) {
    cv::resize(gray_prev_, finest_prev_, finest_size_, 0, 0, cv::INTER_AREA);
  }
  cv::resize(gray_next_, finest_next_, finest_size_, 0, 0, cv::INTER_AREA);
  calc(finest_prev_, finest_next_, out.forward);
  calc(finest_next_, finest_prev_, out.backward);
}

FlowPair FlowEstimator::compute(const cv::Mat& prev, const cv::Mat& next) {
  to_flow_gray(prev, gray_prev_);
  to_flow_gray(next, gray_next_);
  finest_prev_.release();
  have_prev_ = false;  // the buffers now hold these frames, not the stream's
  FlowPair out;
  run(out);
  return out;
}

bool FlowEstimator::push(const cv::Mat& frame, FlowPair& out) {
  if (!have_prev_) {
    to_flow_gray(frame, gray_prev_);
    finest_prev_.release();
    have_prev_ = true;
    return false;
  }
  to_flow_gray(frame, gray_next_);
  run(out);
  cv::swap(gray_prev_, gray_next_);
  cv::swap(finest_prev_, finest_next_);
  return true;
}

void remove_ois_motion(cv::Mat& flow, const core::FrameTiming& from, const core::FrameTiming& to,
                       cv::Size frame_size, const OisSampler& ois) {
  if (flow.type() != CV_32FC2) {
    throw std::invalid_argument("remove_ois_motion: flow must be CV_32FC2");
  }
  if (frame_size.width <= 0 || frame_size.height <= 0) {
    throw std::invalid_argument("remove_ois_motion: frame size must be positive");
  }
  const int rows = flow.rows;
  const double sx = static_cast<double>(flow.cols) / frame_size.width;
  const double sy = static_cast<double>(rows) / frame_size.height;
  // The offset is linear in time between samples and time is linear in the row, so a table of
  // the offset at each flow row, linearly interpolated, reproduces it at the landing row.
  auto row_time = [&](const core::FrameTiming& f, double flow_row) {
    const double frame_row = flow_row / sy;
    return f.t_start_ns + static_cast<core::TimeNs>(static_cast<double>(f.readout_ns) * frame_row /
                                                    frame_size.height);
  };
  std::vector<Eigen::Vector2d> from_offset(rows);
  std::vector<Eigen::Vector2d> to_offset(rows);
  for (int y = 0; y < rows; ++y) {
    from_offset[y] = ois(row_time(from, y));
    to_offset[y] = ois(row_time(to, y));
  }
  for (int y = 0; y < rows; ++y) {
    auto* p = flow.ptr<cv::Vec2f>(y);
    const Eigen::Vector2d o0 = from_offset[y];
    for (int x = 0; x < flow.cols; ++x) {
      const double y1 = std::clamp(static_cast<double>(y) + p[x][1], 0.0, rows - 1.0);
      const int i = std::min(static_cast<int>(y1), rows - 2 < 0 ? 0 : rows - 2);
      const double a = rows > 1 ? y1 - i : 0.0;
      const Eigen::Vector2d o1 =
          rows > 1 ? (1.0 - a) * to_offset[i] + a * to_offset[i + 1] : to_offset[0];
      p[x][0] -= static_cast<float>((o1.x() - o0.x()) * sx);
      p[x][1] -= static_cast<float>((o1.y() - o0.y()) * sy);
    }
  }
}

}  // namespace dvs::video
