#pragma once

#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dvs/core/model/rotation_flow.hpp"
#include "dvs/core/motion/pose_history.hpp"
#include "dvs/core/motion/pose_queue.hpp"
#include "dvs/engine/autodiff/tape.hpp"
#include "dvs/engine/nn/network.hpp"

// The stabilization model in one place, for dvs_run and dvs_train alike: the network input of
// docs/architecture.md §4.5 (pose features from the core's pose history, the flow input), the
// network step of §4.6 on the engine, and the output handling of §4.7 with the virtual-pose
// feedback.
namespace dvs::core::model {

struct ModelOptions {
  HistoryParams history;
  // false: the sensor-only model (the stage-2 model of §5): the flow code is all zeros, so the
  // encoder is never run and needs no flow; the rest of the network is unchanged.
  bool use_flow = true;
  // What the flow input holds: the measured flow (raw) or the measured flow minus the flow the
  // measured rotation predicts (residual, rotation_flow.hpp). The network sees it as given; the
  // callers that build it (dvs_train's trainer, online::LearnedPredictor) read this.
  FlowInputKind flow_input = FlowInputKind::kRaw;
  // The soft threshold is for inference only (training never applies it). dvs_train stores the
  // one it recommends in the weight file; reading a file without it gives the reference's 0.0006.
  OutputOptions output;
  // The pose the network's step Δq is applied to. Unset: the previous virtual pose (the paper's
  // V_k = Δq ⊗ V(T − Δ)). Set: that pose carried along by the online Gaussian smoother's own
  // step over the real path (smoothing::gaussian_smoothed with this sigma and look-ahead),
  // V_k = Δq ⊗ V(T − Δ) ⊗ G(T − Δ)* ⊗ G(T): with Δq = identity the virtual camera keeps its
  // offset from the smoother and moves as it does, so the network learns corrections to a
  // smoother that already uses a long look-ahead, which adds to the model's own
  // (LearnedPredictor::lookahead_ns). Δq stays a step, as in the paper, so the noise of the
  // network's output is integrated rather than added to the pose (an earlier form, V_k = Δq ⊗
  // G(T), left 6× the smoother's high-frequency rotation; weights/README.md).
  // Header: model.base_sigma_ns, model.base_lookahead_ns.
  struct GaussianBase {
    TimeNs sigma_ns = 500'000'000;
    TimeNs lookahead_ns = 1'000'000'000;
  };
  std::optional<GaussianBase> base;
};

// Throws std::invalid_argument unless sigma is in [1 ms, 10 s] and the look-ahead in [0, 10 s].
void validate_base(const ModelOptions::GaussianBase& base);
// The pose Δq is applied to at step t: `previous_virtual` = V(T − Δ), carried by the Gaussian
// base's step from T − Δ to T when the model has one.
Quat step_base_pose(const ModelOptions& options, const PoseSource& real, TimeNs t,
                    const Quat& previous_virtual);
// How far past and ahead of t the base reads the real path (0, 0 without a base).
TimeNs base_history_ns(const ModelOptions& options);
TimeNs base_lookahead_ns(const ModelOptions& options);

// The model's keys in a weight file's header ("model.*"), and back (missing keys: defaults).
// "model.flow_input" is written only when it is not raw, so raw models' files stay as they were.
std::map<std::string, std::string> model_header(const ModelOptions& options);
ModelOptions model_options_from_header(const std::map<std::string, std::string>& header);

// A network configuration for a flow input of h×w (the reference is 270×480 with 5 conv stages
// of pool 4). Smaller inputs drop conv stages so that the last one is about 1×1.
engine::nn::NetworkConfig network_config_for_flow(int h, int w);

// The 92 pose floats (84 real, then 8 virtual) for step T; out.size() must be 4·(21 + 2) for
// the default history. The virtual poses come from `virtual_poses` (the real pose while it is too
// short), exactly as pose_history.hpp documents.
HistoryStatus pose_features(const PoseSource& real, const PoseSource& virtual_poses, TimeNs t,
                            const HistoryParams& params, std::span<float> out);
std::size_t pose_feature_count(const HistoryParams& params);

// flow_input's rule for one flow sample: not finite, or larger than 1e9 (Middlebury "unknown"),
// is zero motion.
inline float finite_flow_or_zero(float v) {
  return std::isfinite(v) && std::abs(v) < 1e9f ? v : 0.0f;
}

// The network's flow input [4][h][w] from forward and backward flows given as interleaved (u, v)
// pixels of a src_w×src_h flow image: each flow is normalized by its image size (u/src_w,
// v/src_h, the fix of the reference's swapped x/y) and box-averaged down to w×h (normalized flow
// does not depend on resolution). src sizes must be multiples-or-larger of w, h. Values that are
// not finite or larger than 1e9 (Middlebury "unknown") count as zero motion.
void flow_input(std::span<const float> forward_uv, std::span<const float> backward_uv, int src_w,
                int src_h, int w, int h, std::span<float> out);

// One network step: flow [n][4][h][w] (ignored, and may be invalid, for sensor-only models),
// poses [n][pose_features] -> unit Δq [n][4]; `state` advances.
engine::Var model_step(const engine::nn::Network& net, engine::Tape& tape, bool use_flow,
                       engine::Var flow, engine::Var poses, engine::nn::Network::State& state);

// The online model: step after step, it builds the features, runs the network (no recording),
// applies the output step and feeds the virtual pose back. Holds the LSTM state between steps.
class OnlineModel {
 public:
  OnlineModel(std::unique_ptr<engine::nn::Network> net, const ModelOptions& options);
  // Loads a weight file (dvs_train's output); throws engine::io::WeightFileError. Without
  // `output`, the file's own output options (its recommended soft threshold) apply.
  static OnlineModel load(const std::string& path,
                          const std::optional<OutputOptions>& output = std::nullopt);

  struct Step {
    Quat delta;         // the network's unit Δq
    Quat virtual_pose;  // V_k, absolute (world → virtual camera)
    HistoryStatus status;
  };
  // Step at frame centre time t (increasing). `flow` is the [4][h][w] network input (from
  // flow_input, minus rotation_flow for residual models), or empty: zeros for models that use a
  // flow (no frame pair), ignored by sensor-only models.
  Step step(const PoseSource& real, TimeNs t, std::span<const float> flow = {});
  void reset();

  const ModelOptions& options() const { return options_; }
  const engine::nn::Network& network() const { return *net_; }
  const PoseQueue& virtual_poses() const { return virtual_; }

 private:
  std::unique_ptr<engine::nn::Network> net_;
  ModelOptions options_;
  engine::Tape tape_;
  std::vector<std::vector<float>> h_, c_;
  PoseQueue virtual_;
  std::vector<float> features_;
  std::vector<float> zero_flow_;
};

}  // namespace dvs::core::model
