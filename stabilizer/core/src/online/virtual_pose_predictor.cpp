#include "dvs/core/online/virtual_pose_predictor.hpp"

#include <stdexcept>
#include <string>

#include <algorithm>
#include <utility>

#include "dvs/core/model/input_window.hpp"
#include "dvs/engine/io/weights_file.hpp"

namespace dvs::core::online {

LearnedPredictor::LearnedPredictor(model::OnlineModel model) : model_(std::move(model)) {}

std::unique_ptr<LearnedPredictor> LearnedPredictor::load(
    const std::string& path, bool sensor_only, const std::optional<OutputOptions>& output) {
  const engine::io::WeightFile file = engine::io::load_weights(path);
  model::ModelOptions options = model::model_options_from_header(file.header);
  if (output) {
    options.output = *output;
  }
  if (sensor_only) {
    options.use_flow = false;
  }
  return std::make_unique<LearnedPredictor>(
      model::OnlineModel(engine::io::network_from_weights(file, path), options));
}

void LearnedPredictor::set_warmup_steps(int steps) {
  if (steps < 0 || steps > 1000) {
    throw std::invalid_argument("LearnedPredictor: warm-up steps must be in [0, 1000], got " +
                                std::to_string(steps));
  }
  if (started_) {
    throw std::logic_error("LearnedPredictor: warm-up set after the first frame");
  }
  warmup_steps_ = steps;
}

void LearnedPredictor::set_frame_camera(const Intrinsics& camera, TimeNs readout_ns) {
  camera_ = camera;
  readout_ns_ = readout_ns;
}

Quat LearnedPredictor::predict(const PoseSource& real, TimeNs t, std::span<const float> flow) {
  if (!started_) {
    started_ = true;
    const TimeNs step = model_.options().history.step_ns;
    for (int k = warmup_steps_; k >= 1; --k) {
      model_.step(real, t - k * step, {});  // zero flow
    }
  }
  std::span<const float> input = flow;
  const model::ModelOptions& o = model_.options();
  if (o.use_flow && o.flow_input == model::FlowInputKind::kResidual && !flow.empty()) {
    if (!camera_) {
      throw std::logic_error("LearnedPredictor: a residual-flow model needs set_frame_camera");
    }
    if (!prev_t_) {
      input = {};  // no previous frame to pair with: nothing to subtract from, as no flow
    } else {
      residual_.assign(flow.begin(), flow.end());
      model::subtract_rotation_flow(real, {*prev_t_, t, readout_ns_, *camera_}, flow_width(),
                                    flow_height(), residual_);
      input = residual_;
    }
  }
  prev_t_ = t;
  return model_.step(real, t, input).virtual_pose;
}

TimeNs LearnedPredictor::lookahead_ns() const {
  return model::input_window(model_.options()).lookahead_ns;
}

TimeNs LearnedPredictor::history_ns() const {
  // The first frame's warm-up starts warmup_steps·Δ before it.
  return model::input_window(model_.options(), warmup_steps_).history_ns;
}

int LearnedPredictor::flow_width() const {
  return model_.network().config().in_w;
}
int LearnedPredictor::flow_height() const {
  return model_.network().config().in_h;
}

ExponentialPredictor::ExponentialPredictor(const smoothing::ExponentialOptions& options)
    : options_(options), smoother_(options) {}

Quat ExponentialPredictor::predict(const PoseSource& real, TimeNs t, std::span<const float>) {
  return smoother_.next([&real](TimeNs s) { return real.at(s).q; }, t);
}

GaussianPredictor::GaussianPredictor(const smoothing::GaussianOptions& options)
    : options_(options) {
  if (options_.max_future_ns < 0) {
    throw std::invalid_argument("GaussianPredictor: an online smoother needs a look-ahead >= 0");
  }
}

TimeNs GaussianPredictor::history_ns() const {
  return smoothing::gaussian_history_ns(options_);
}

Quat GaussianPredictor::predict(const PoseSource& real, TimeNs t, std::span<const float>) {
  return smoothing::gaussian_smoothed([&real](TimeNs s) { return real.at(s).q; }, t, options_,
                                      real.span());
}

Quat RealPosePredictor::predict(const PoseSource& real, TimeNs t, std::span<const float>) {
  return real.at(t).q;
}

}  // namespace dvs::core::online
