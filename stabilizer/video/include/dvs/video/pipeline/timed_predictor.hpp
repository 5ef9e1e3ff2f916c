#pragma once

#include <memory>
#include <string>
#include <utility>

#include "dvs/core/online/virtual_pose_predictor.hpp"
#include "dvs/video/pipeline/frames.hpp"

namespace dvs::video::pipeline {

// Times the predictor's calls, so that the stabilizer's pop() splits into model and mesh time.
class TimedPredictor final : public core::online::VirtualPosePredictor {
 public:
  TimedPredictor(std::unique_ptr<VirtualPosePredictor> inner, double& seconds)
      : inner_(std::move(inner)), seconds_(seconds) {}
  core::Quat predict(const core::PoseSource& real, core::TimeNs t,
                     std::span<const float> flow) override {
    const auto t0 = Clock::now();
    const core::Quat q = inner_->predict(real, t, flow);
    seconds_ += since(t0);
    return q;
  }
  core::TimeNs lookahead_ns() const override { return inner_->lookahead_ns(); }
  core::TimeNs history_ns() const override { return inner_->history_ns(); }
  bool uses_flow() const override { return inner_->uses_flow(); }
  int flow_width() const override { return inner_->flow_width(); }
  int flow_height() const override { return inner_->flow_height(); }
  void set_frame_camera(const core::Intrinsics& camera, core::TimeNs readout_ns) override {
    inner_->set_frame_camera(camera, readout_ns);
  }
  std::string name() const override { return inner_->name(); }

 private:
  std::unique_ptr<VirtualPosePredictor> inner_;
  double& seconds_;
};

}  // namespace dvs::video::pipeline
