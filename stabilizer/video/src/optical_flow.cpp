#include "dvs/video/optical_flow.hpp"

#include <algorithm>
#include <cctype>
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
}  // namespace

FlowEstimator::FlowEstimator(cv::Size flow_size, FlowPreset preset)
    : flow_size_(flow_size), dis_(cv::DISOpticalFlow::create(to_cv_preset(preset))) {
  if (flow_size.width < 16 || flow_size.height < 16) {
    throw std::invalid_argument("flow size must be at least 16x16, got " +
                                std::to_string(flow_size.width) + "x" +
                                std::to_string(flow_size.height));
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

void FlowEstimator::run(FlowPair& out) {
  // DIS uses a passed-in flow as the initial guess unless it is empty; start fresh each time.
  out.forward.release();
  out.backward.release();
  dis_->calc(gray_prev_, gray_next_, out.forward);
  dis_->calc(gray_next_, gray_prev_, out.backward);
}

FlowPair FlowEstimator::compute(const cv::Mat& prev, const cv::Mat& next) {
  to_flow_gray(prev, gray_prev_);
  to_flow_gray(next, gray_next_);
  have_prev_ = false;  // the buffers now hold these frames, not the stream's
  FlowPair out;
  run(out);
  return out;
}

bool FlowEstimator::push(const cv::Mat& frame, FlowPair& out) {
  if (!have_prev_) {
    to_flow_gray(frame, gray_prev_);
    have_prev_ = true;
    return false;
  }
  to_flow_gray(frame, gray_next_);
  run(out);
  cv::swap(gray_prev_, gray_next_);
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
