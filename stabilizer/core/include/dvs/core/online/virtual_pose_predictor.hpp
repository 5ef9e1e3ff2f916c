#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>

#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/motion/pose_lookup.hpp"
#include "dvs/core/smoothing/baselines.hpp"

namespace dvs::core::online {

// The part of the online stabilizer that decides where the virtual camera looks: the learned
// model (docs/architecture.md §4.5-4.7) or a gyro-only baseline. The stabilizer calls predict()
// once per frame, in frame order, when the real poses cover the frame's centre time +
// lookahead_ns().
class VirtualPosePredictor {
 public:
  virtual ~VirtualPosePredictor() = default;
  // Virtual orientation (world -> virtual camera) for the frame centred at t. `flow` is the
  // [4][h][w] network input between the previous frame and this one (flow_shape()), or empty.
  virtual Quat predict(const PoseSource& real, TimeNs t, std::span<const float> flow) = 0;
  // How far past the frame centre the real poses must reach before predict() is called.
  virtual TimeNs lookahead_ns() const = 0;
  // How far before the frame centre the real poses are read (what the queues must keep).
  virtual TimeNs history_ns() const = 0;
  // True when predict() needs a flow input; then flow_width/height give its size.
  virtual bool uses_flow() const { return false; }
  virtual int flow_width() const { return 0; }
  virtual int flow_height() const { return 0; }
  // The frames' pinhole and readout, for predictors that relate the flow to the poses (a model
  // with a residual flow input); the others ignore it. The stabilizer sets it before each frame.
  virtual void set_frame_camera(const Intrinsics& /*camera*/, TimeNs /*readout_ns*/) {}
  virtual std::string name() const = 0;
};

// The learned model on the engine, with its LSTM state and virtual-pose feedback.
class LearnedPredictor final : public VirtualPosePredictor {
 public:
  explicit LearnedPredictor(model::OnlineModel model);
  // Loads a weight file (throws engine::io::WeightFileError naming it). sensor_only runs the
  // model with a zero flow code (no flow needed), whatever the file was trained with. Without
  // `output`, the file's recommended output options (soft threshold) apply.
  static std::unique_ptr<LearnedPredictor> load(
      const std::string& path, bool sensor_only,
      const std::optional<OutputOptions>& output = std::nullopt);

  // For a residual model (model.flow_input=residual) a non-empty `flow` is the measured flow
  // input between the previous predict()'s frame and this one; the rotation `real` predicts
  // between those two frame centres (set_frame_camera: the pinhole and readout) is subtracted
  // from it here, the same call dvs_train makes. An empty flow is zeros for either kind.
  Quat predict(const PoseSource& real, TimeNs t, std::span<const float> flow) override;
  void set_frame_camera(const Intrinsics& camera, TimeNs readout_ns) override;
  TimeNs lookahead_ns() const override;
  TimeNs history_ns() const override;
  bool uses_flow() const override { return model_.options().use_flow; }
  int flow_width() const override;
  int flow_height() const override;
  std::string name() const override { return "learned"; }
  const model::OnlineModel& model() const { return model_; }

  // Before its first frame at T, the model is run at T − kΔ for k = steps … 1 on the real poses
  // (zero flow; the log's data, clamped where it starts later), its outputs fed back as usual, so
  // that the LSTM state and the virtual poses have settled when the video starts. 0: none.
  // Without it, a model started from a zero state jerks for its first ~0.5 s: on the bundled
  // phone sample the path's high-frequency residual over frames 0-15 was 0.123 deg against 0.029
  // with 25 steps (0.036 for the EIS), over the whole 103 frames 0.049 against 0.020 (EIS 0.024);
  // from the second second on the two runs agree.
  static constexpr int kDefaultWarmupSteps = 25;  // 1 s at Δ = 40 ms
  void set_warmup_steps(int steps);
  int warmup_steps() const { return warmup_steps_; }

 private:
  model::OnlineModel model_;
  int warmup_steps_ = kDefaultWarmupSteps;
  bool started_ = false;
  std::optional<Intrinsics> camera_;
  TimeNs readout_ns_ = 0;
  std::optional<TimeNs> prev_t_;  // the previous frame's centre (the flow pair's first frame)
  std::vector<float> residual_;
};

// Classic EIS: the causal exponential smoother with look-ahead (core smoothing area).
class ExponentialPredictor final : public VirtualPosePredictor {
 public:
  explicit ExponentialPredictor(const smoothing::ExponentialOptions& options = {});
  Quat predict(const PoseSource& real, TimeNs t, std::span<const float> flow) override;
  TimeNs lookahead_ns() const override { return options_.lookahead_ns; }
  TimeNs history_ns() const override { return 0; }
  std::string name() const override { return "exponential"; }

 private:
  smoothing::ExponentialOptions options_;
  smoothing::CausalExponentialSmoother smoother_;
};

// Online Gaussian smoothing with a look-ahead (smoothing::gaussian_smoothed with max_future_ns):
// the Gaussian-weighted local linear fit of the real path over [t − 3σ, t + look-ahead], cut to
// the real poses' span() at either end of the log (the look-ahead shrinks there). The simple
// smoother to beat at the same latency (bench/real_motion tunes it beside the EIS).
class GaussianPredictor final : public VirtualPosePredictor {
 public:
  explicit GaussianPredictor(const smoothing::GaussianOptions& options);  // max_future_ns >= 0
  Quat predict(const PoseSource& real, TimeNs t, std::span<const float> flow) override;
  TimeNs lookahead_ns() const override { return options_.max_future_ns; }
  TimeNs history_ns() const override;
  std::string name() const override { return "gaussian"; }

 private:
  smoothing::GaussianOptions options_;
};

// No smoothing: the virtual camera is the real one at the frame centre (only the rolling shutter
// and the OIS are corrected).
class RealPosePredictor final : public VirtualPosePredictor {
 public:
  Quat predict(const PoseSource& real, TimeNs t, std::span<const float> flow) override;
  TimeNs lookahead_ns() const override { return 0; }
  TimeNs history_ns() const override { return 0; }
  std::string name() const override { return "none"; }
};

}  // namespace dvs::core::online
