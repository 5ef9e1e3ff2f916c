#include "dvs/video/flow_features.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/motion/orientation_track.hpp"

namespace dvs::video {

cv::Size dis_size(int model_w, int model_h, int wanted_w) {
  const int k = std::max(1, static_cast<int>(std::lround(static_cast<double>(wanted_w) / model_w)));
  return {model_w * k, model_h * k};
}

OisSampler video_ois_sampler(const core::SensorLog& log, cv::Size frame_size) {
  if (log.ois.empty()) {
    return {};
  }
  if (!log.intrinsics) {
    throw std::invalid_argument(log.source +
                                ": the sensor log has OIS but no intrinsics to scale it by");
  }
  const double sx = static_cast<double>(frame_size.width) / log.intrinsics->width;
  const double sy = static_cast<double>(frame_size.height) / log.intrinsics->height;
  return [&log, sx, sy](core::TimeNs t) {
    const core::OisLookup o = core::ois_at(log.ois, t);
    return Eigen::Vector2d(o.ox * sx, o.oy * sy);
  };
}

LumaFormat luma_format_of(const VideoReader& reader) {
  return {reader.sample_bits(), reader.info().full_range};
}

namespace {

FlowEstimator make_estimator(const FlowFeatureOptions& o) {
  if (o.model_w <= 0 || o.model_h <= 0 || o.flow_width <= 0) {
    throw std::invalid_argument("flow features: the model size " + std::to_string(o.model_w) + "x" +
                                std::to_string(o.model_h) + " and the DIS width " +
                                std::to_string(o.flow_width) + " must be positive");
  }
  return FlowEstimator(dis_size(o.model_w, o.model_h, o.flow_width), o.preset);
}

}  // namespace

FlowFeatures::FlowFeatures(const FlowFeatureOptions& options, cv::Size frame_size, OisSampler ois)
    : model_w_(options.model_w),
      model_h_(options.model_h),
      frame_size_(frame_size),
      ois_(std::move(ois)),
      estimator_(make_estimator(options)) {
  if (!ois_ && estimator_.finest_shift() > 0) {
    estimator_.keep_finest_level(true);
    coarse_.emplace(estimator_.finest_size(), estimator_.flow_size(), cv::Size(model_w_, model_h_),
                    estimator_.finest_shift());
  }
}

bool FlowFeatures::push(const cv::Mat& frame, const core::FrameTiming& timing,
                        std::span<float> out) {
  const core::FrameTiming prev = std::exchange(prev_timing_, timing);
  if (!estimator_.push(frame, pair_)) {
    return false;
  }
  if (out.size() != input_size()) {
    throw std::invalid_argument("flow features: the output holds " + std::to_string(out.size()) +
                                " floats, expected " + std::to_string(input_size()));
  }
  if (coarse_) {
    coarse_->apply(pair_.forward, pair_.backward, out);
    return true;
  }
  if (ois_) {
    remove_ois_motion(pair_.forward, prev, timing, frame_size_, ois_);
    remove_ois_motion(pair_.backward, timing, prev, frame_size_, ois_);
  }
  const cv::Mat fw = pair_.forward.isContinuous() ? pair_.forward : pair_.forward.clone();
  const cv::Mat bw = pair_.backward.isContinuous() ? pair_.backward : pair_.backward.clone();
  const std::size_t n = static_cast<std::size_t>(fw.total()) * 2;
  core::model::flow_input({fw.ptr<float>(), n}, {bw.ptr<float>(), n}, fw.cols, fw.rows, model_w_,
                          model_h_, out);
  return true;
}

}  // namespace dvs::video

namespace dvs::video {

bool FlowFeatures::push_i420(const cv::Mat& i420, LumaFormat format,
                             const core::FrameTiming& timing, std::span<float> out) {
  if (i420.cols != frame_size_.width || i420.rows != frame_size_.height * 3 / 2) {
    throw std::invalid_argument("flow features: expected a " + std::to_string(frame_size_.width) +
                                "x" + std::to_string(frame_size_.height) + " I420 frame");
  }
  return push_luma(i420.rowRange(0, frame_size_.height), format, timing, out);
}

bool FlowFeatures::push_luma(const cv::Mat& y, LumaFormat format, const core::FrameTiming& timing,
                             std::span<float> out) {
  if (y.size() != frame_size_) {
    throw std::invalid_argument("flow features: expected a " + std::to_string(frame_size_.width) +
                                "x" + std::to_string(frame_size_.height) + " luma plane");
  }
  flow_luma(y, format, estimator_.flow_size(), gray_);
  return push(gray_, timing, out);
}

}  // namespace dvs::video
