// dvs_run's pipeline end to end on small synthetic clips made at test time (no video committed):
// residual jitter against the known truth, fixed vs float pipeline, and run-to-run determinism.
#include "dvs/video/run_pipeline.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "dvs/core/model/stab_model.hpp"
#include "dvs/video/path_metrics.hpp"
#include "dvs/video/synth/synth_clip.hpp"

namespace dvs::video {
namespace {

namespace fs = std::filesystem;

cv::Mat scene() {
  const cv::Mat s = cv::imread(std::string(DVS_SOURCE_DIR) + "/tests/data/video/scene_800x600.jpg");
  if (s.empty())
    throw std::runtime_error("missing fixture tests/data/video/scene_800x600.jpg");
  return s;
}

struct Clip {
  fs::path video;
  core::SensorLog log;
  core::smoothing::PosePath truth;  // intended orientation at every gyro sample
  core::Intrinsics k;
};

// A 320x180, 2 s walking clip with a rolling shutter (and OIS when asked).
Clip make_clip(const std::string& name, bool ois) {
  synth::SynthOptions o;
  o.profile = "walking";
  o.seed = 7;
  o.width = 320;
  o.height = 180;
  o.duration_s = 2.0;
  o.ois = ois;
  o.scene_fov_scale = 1.5;
  synth::SynthClip clip(o, scene());
  Clip c;
  c.video = fs::path(testing::TempDir()) / ("dvs_run_" + name + ".mp4");
  {
    VideoWriter w(c.video, {o.width, o.height}, o.fps);
    cv::Mat f;
    for (int i = 0; i < clip.frame_count(); ++i) {
      clip.render(i, f);
      w.write(f);
    }
    w.close();
  }
  c.log = clip.log();
  c.log.source = name;
  c.truth = clip.intended_path();
  c.k = clip.intrinsics();
  return c;
}

const Clip& walking_clip() {
  static const Clip c = make_clip("walking", false);
  return c;
}

RunOptions quiet_options() {
  RunOptions o;
  o.zoom = 1.2;
  return o;
}

std::vector<cv::Mat> read_all(const fs::path& p) {
  VideoReader r(p);
  std::vector<cv::Mat> frames;
  cv::Mat f;
  while (r.read(f))
    frames.push_back(f.clone());
  return frames;
}

// A small random flow model (untrained): exercises flow -> features -> network -> mesh.
std::unique_ptr<core::online::VirtualPosePredictor> small_flow_model() {
  engine::nn::NetworkConfig cfg = core::model::network_config_for_flow(32, 56);
  cfg.lstm_hidden = {16, 16};
  cfg.fc_hidden = 16;
  auto net = std::make_unique<engine::nn::Network>(cfg);
  net->init(3);
  core::model::ModelOptions mo;
  mo.use_flow = true;
  return std::make_unique<core::online::LearnedPredictor>(
      core::model::OnlineModel(std::move(net), mo));
}

TEST(RunPipeline, ExponentialBaselineCutsTheJitterAgainstTheTruth) {
  const Clip& c = walking_clip();
  const fs::path out = fs::path(testing::TempDir()) / "dvs_run_walking_out.mp4";
  const RunResult r = run_stabilizer(
      c.video, c.log, out, std::make_unique<core::online::ExponentialPredictor>(), quiet_options());
  ASSERT_EQ(r.frames, static_cast<long>(c.log.frames.size()));
  EXPECT_TRUE(fs::exists(out));
  PathResidualOptions po;
  po.focal_px = c.k.fx;
  const PathResidual in = path_residual(r.real_path, c.truth, po);
  const PathResidual st = path_residual(r.virtual_path, c.truth, po);
  // Stated factor: the output's high-frequency residual is at most half the input's.
  EXPECT_LT(st.hf_rms_deg, 0.5 * in.hf_rms_deg) << in.hf_rms_deg << " -> " << st.hf_rms_deg;
  EXPECT_GT(in.hf_rms_deg, 0.05);  // the clip does shake
  std::printf("high-frequency residual rotation: input %.4f deg, output %.4f deg (x%.2f)\n",
              in.hf_rms_deg, st.hf_rms_deg, st.hf_rms_deg / in.hf_rms_deg);
  const auto frames = read_all(out);
  EXPECT_EQ(static_cast<long>(frames.size()), r.frames);
}

TEST(RunPipeline, FixedAndFloatPipelinesRenderTheSameFrames) {
  const Clip& c = walking_clip();
  const fs::path a = fs::path(testing::TempDir()) / "dvs_run_float.mp4";
  const fs::path b = fs::path(testing::TempDir()) / "dvs_run_fixed.mp4";
  RunOptions o = quiet_options();
  const RunResult ra =
      run_stabilizer(c.video, c.log, a, std::make_unique<core::online::ExponentialPredictor>(), o);
  o.pipeline = core::online::RotationPipeline::kFixed;
  const RunResult rb =
      run_stabilizer(c.video, c.log, b, std::make_unique<core::online::ExponentialPredictor>(), o);
  ASSERT_EQ(ra.frames, rb.frames);
  for (std::size_t k = 0; k < ra.virtual_path.size(); ++k) {
    // 1 px at the frame centre is 1/f rad; the two agree far inside that.
    EXPECT_LT(core::angle_between(ra.virtual_path.q[k], rb.virtual_path.q[k]), 0.01 / c.k.fx);
  }
  const auto fa = read_all(a);
  const auto fb = read_all(b);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t k = 0; k < fa.size(); ++k) {
    cv::Mat diff;
    cv::absdiff(fa[k], fb[k], diff);
    // Sub-pixel map differences change a few grey levels at edges, not whole pixels of motion.
    EXPECT_LT(cv::mean(diff)[0], 1.0) << k;
  }
}

TEST(RunPipeline, TwoRunsGiveIdenticalOutputWithFlowAndOis) {
  const Clip c = make_clip("walking_ois", true);
  const fs::path a = fs::path(testing::TempDir()) / "dvs_run_det_a.mp4";
  const fs::path b = fs::path(testing::TempDir()) / "dvs_run_det_b.mp4";
  RunOptions o = quiet_options();
  o.flow_width = 112;
  const RunResult ra = run_stabilizer(c.video, c.log, a, small_flow_model(), o);
  const RunResult rb = run_stabilizer(c.video, c.log, b, small_flow_model(), o);
  ASSERT_EQ(ra.frames, static_cast<long>(c.log.frames.size()));
  EXPECT_GT(ra.stages.flow, 0.0);
  ASSERT_EQ(ra.virtual_path.size(), rb.virtual_path.size());
  for (std::size_t k = 0; k < ra.virtual_path.size(); ++k) {
    EXPECT_EQ(ra.virtual_path.q[k].x, rb.virtual_path.q[k].x);
    EXPECT_EQ(ra.virtual_path.q[k].w, rb.virtual_path.q[k].w);
  }
  const auto fa = read_all(a);
  const auto fb = read_all(b);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t k = 0; k < fa.size(); ++k) {
    EXPECT_EQ(cv::norm(fa[k], fb[k], cv::NORM_INF), 0.0) << k;
  }
}

TEST(RunPipeline, MismatchedFrameCountFailsWithoutLeavingAnOutput) {
  const Clip& c = walking_clip();
  core::SensorLog shorter = c.log;
  shorter.frames.resize(shorter.frames.size() - 5);
  const fs::path out = fs::path(testing::TempDir()) / "dvs_run_mismatch.mp4";
  fs::remove(out);
  try {
    run_stabilizer(c.video, shorter, out, std::make_unique<core::online::RealPosePredictor>(),
                   quiet_options());
    FAIL() << "expected a frame count error";
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find("mismatched frame count"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(fs::path(testing::TempDir()) / "dvs_run_mismatch.partial.mp4"));
}

}  // namespace
}  // namespace dvs::video
