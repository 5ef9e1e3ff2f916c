#include "dvs/core/online/virtual_pose_predictor.hpp"

#include <algorithm>
#include <utility>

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

Quat LearnedPredictor::predict(const PoseSource& real, TimeNs t, std::span<const float> flow) {
  return model_.step(real, t, flow).virtual_pose;
}

TimeNs LearnedPredictor::lookahead_ns() const {
  const HistoryParams& h = model_.options().history;
  return h.future_real * h.step_ns;
}

TimeNs LearnedPredictor::history_ns() const {
  const HistoryParams& h = model_.options().history;
  // Real poses back to T - past_real·Δ; the anchor and the virtual fallback reach T - 2Δ.
  return (std::max(h.past_real, h.past_virtual) + 1) * h.step_ns;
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

Quat RealPosePredictor::predict(const PoseSource& real, TimeNs t, std::span<const float>) {
  return real.at(t).q;
}

}  // namespace dvs::core::online
