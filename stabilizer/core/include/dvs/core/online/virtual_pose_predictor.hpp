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

  Quat predict(const PoseSource& real, TimeNs t, std::span<const float> flow) override;
  TimeNs lookahead_ns() const override;
  TimeNs history_ns() const override;
  bool uses_flow() const override { return model_.options().use_flow; }
  int flow_width() const override;
  int flow_height() const override;
  std::string name() const override { return "learned"; }
  const model::OnlineModel& model() const { return model_; }

 private:
  model::OnlineModel model_;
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
