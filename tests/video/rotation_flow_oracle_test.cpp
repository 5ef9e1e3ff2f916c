// The residual flow input against a clip dvs did not render (tests/data/oracle-clip: pure
// rotation, a real hand-held gyro, rolling shutter 20 ms): DIS flow on the decoded frames, exactly
// as dvs_run computes it, minus the flow model::rotation_flow predicts from the clip's own gyro
// log must leave little. A sign, axis, readout or forward/backward slip leaves about the flow
// itself or more.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "dvs/core/model/rotation_flow.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/online/virtual_pose_predictor.hpp"
#include "dvs/video/flow_features.hpp"
#include "dvs/video/run_pipeline.hpp"
#include "dvs/video/video_io.hpp"
#include "dvs/video/video_recording.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

const std::string kClip = std::string(DVS_SOURCE_DIR) + "/tests/data/oracle-clip/steady26_walk.mp4";
constexpr double kFocal = 466.7;  // the clip's README: the log has no intrinsics
constexpr int kW = 60, kH = 34;   // the shipped models' flow grid

struct Sums {
  double flow = 0.0, residual = 0.0, swapped = 0.0, negated = 0.0, global = 0.0;
  long cells = 0;
};

// RMS in pixels of each candidate over the inner cells (the outer ring of cells holds content
// that enters or leaves the frame, where DIS has no true match).
Sums measure() {
  core::RecordingHints hints;
  hints.focal_px = kFocal;
  const VideoRecording vr = open_video_recording(kClip, hints);
  const core::SensorLog& log = vr.recording.log;
  const core::OrientationTrack track = core::OrientationTrack::from_gyro(log.gyro);
  const core::Intrinsics cam = *log.intrinsics;
  ReadOptions ro;
  ro.layout = PixelLayout::kI420;
  ro.keep_depth = true;
  VideoReader reader(vr.source, ro);
  const cv::Size size(reader.info().width, reader.info().height);
  FlowFeatures features({kW, kH, 480, FlowPreset::kUltrafast}, size, {});
  const LumaFormat luma = luma_format_of(reader);
  const std::size_t plane = static_cast<std::size_t>(kW) * kH;
  std::vector<float> flow(features.input_size()), pred(flow.size()), pred_global(flow.size());
  Sums s;
  cv::Mat frame;
  for (std::size_t k = 0; reader.read(frame) && k < log.frames.size(); ++k) {
    if (!features.push_i420(frame, luma, log.frames[k], flow)) {
      continue;
    }
    const core::FrameTiming& a = log.frames[k - 1];
    const core::FrameTiming& b = log.frames[k];
    core::model::rotation_flow(track, {a.centre_ns(), b.centre_ns(), b.readout_ns, cam}, kW, kH,
                               pred);
    core::model::rotation_flow(track, {a.centre_ns(), b.centre_ns(), 0, cam}, kW, kH, pred_global);
    for (int c = 0; c < 4; ++c) {
      const double scale = c % 2 == 0 ? cam.width : cam.height;  // back to pixels
      const int other = c ^ 2;                                   // forward <-> backward plane
      for (int y = 1; y + 1 < kH; ++y) {
        for (int x = 1; x + 1 < kW; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * kW + x;
          const double f = flow[c * plane + i] * scale;
          const double p = pred[c * plane + i] * scale;
          const double sw = pred[other * plane + i] * scale;
          const double g = pred_global[c * plane + i] * scale;
          s.flow += f * f;
          s.residual += (f - p) * (f - p);
          s.swapped += (f - sw) * (f - sw);
          s.negated += (f + p) * (f + p);
          s.global += (f - g) * (f - g);
          s.cells += c == 0 ? 1 : 0;
        }
      }
    }
  }
  const double n = 4.0 * static_cast<double>(s.cells);
  for (double* v : {&s.flow, &s.residual, &s.swapped, &s.negated, &s.global}) {
    *v = std::sqrt(*v / n);
  }
  return s;
}

TEST(RotationFlowOracle, DisFlowMinusTheGyrosRotationFlowLeavesLittle) {
  const Sums s = measure();
  std::printf(
      "[oracle] RMS over %ld cells x 4 planes (px): flow %.3f, residual %.3f (%.3f of the flow), "
      "residual ignoring the readout %.3f, forward/backward swapped %.3f, rotation negated %.3f\n",
      s.cells, s.flow, s.residual, s.residual / s.flow, s.global, s.swapped, s.negated);
  ASSERT_GT(s.cells, 100000);
  EXPECT_GT(s.flow, 2.0);  // the clip moves: the ratio means something
  EXPECT_LE(s.residual, 0.2 * s.flow);
  // The slips this guards against leave at least the flow itself.
  EXPECT_GT(s.swapped, s.flow);
  EXPECT_GT(s.negated, s.flow);
  // The rows' own times count: ignoring the 20 ms readout leaves more.
  EXPECT_LT(s.residual, s.global);
}

// dvs_run's pipeline hands a residual model the frames' camera and readout through every
// wrapper around the predictor (a residual model without them refuses to run).
TEST(RotationFlowOracle, DvsRunsPipelineRunsAResidualModel) {
  core::RecordingHints hints;
  hints.focal_px = kFocal;
  const VideoRecording vr = open_video_recording(kClip, hints);
  engine::nn::NetworkConfig c = core::model::network_config_for_flow(kH, kW);
  c.lstm_hidden = {16, 16};
  c.fc_hidden = 16;
  c.code = 8;
  auto net = std::make_unique<engine::nn::Network>(c);
  net->init(2);
  core::model::ModelOptions mo;
  mo.flow_input = core::model::FlowInputKind::kResidual;
  auto p = std::make_unique<core::online::LearnedPredictor>(
      core::model::OnlineModel(std::move(net), mo));
  RunOptions o;
  o.zoom = 1.15;
  const auto dir = testing::scratch("residual-run");
  const RunResult r =
      run_stabilizer(vr.source, vr.recording.log, dir / "residual.mp4", std::move(p), o);
  EXPECT_EQ(r.real_path.size(), vr.recording.log.frames.size());
}

}  // namespace
}  // namespace dvs::video
