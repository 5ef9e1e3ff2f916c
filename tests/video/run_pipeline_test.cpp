// dvs_run's pipeline end to end on small synthetic clips made at test time (no video committed):
// residual jitter against the known truth, fixed vs float pipeline, and run-to-run determinism.
#include "dvs/video/run_pipeline.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "av_test_clip.hpp"
#include "dvs/core/horizon/gravity_estimator.hpp"
#include "dvs/core/lens/lens_profile.hpp"
#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/online/frame_coverage.hpp"
#include "dvs/video/image_motion.hpp"
#include "dvs/video/path_metrics.hpp"
#include "dvs/video/synth/synth_clip.hpp"
#include "dvs/video/video_recording.hpp"
#include "dvs/video/video_timestamps.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

namespace fs = std::filesystem;

cv::Mat scene() {
  const cv::Mat s = cv::imread(std::string(DVS_SOURCE_DIR) + "/tests/data/video/scene_800x600.jpg");
  if (s.empty())
    throw std::runtime_error("missing fixture tests/data/video/scene_800x600.jpg");
  return s;
}

// This run's own folder (unique per process) for the clips and outputs of these tests.
const fs::path& run_dir() {
  static const fs::path dir = testing::scratch("run_pipeline");
  return dir;
}

// Every frame of `clip` into `video`, at its own size and rate.
void write_frames(synth::SynthClip& clip, const synth::SynthOptions& o, const fs::path& video) {
  VideoWriter w(video, {o.width, o.height}, o.fps);
  cv::Mat f;
  for (int i = 0; i < clip.frame_count(); ++i) {
    clip.render(i, f);
    w.write(f);
  }
  w.close();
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
  c.video = run_dir() / ("dvs_run_" + name + ".mp4");
  write_frames(clip, o, c.video);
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
  // Lossless x264: the frame comparisons below see the rendering, not the encoder's choices.
  o.encode.crf = 0;
  o.encode.preset = "ultrafast";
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
  const fs::path out = run_dir() / "dvs_run_walking_out.mp4";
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
  const fs::path a = run_dir() / "dvs_run_float.mp4";
  const fs::path b = run_dir() / "dvs_run_fixed.mp4";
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

// The second run is serial (no decode, render or encode thread, one OpenCV thread): the pipeline's
// threads change when work is done, never what it gives.
TEST(RunPipeline, ThreadedAndSerialRunsGiveIdenticalOutputWithFlowAndOis) {
  const Clip c = make_clip("walking_ois", true);
  const fs::path a = run_dir() / "dvs_run_det_a.mp4";
  const fs::path b = run_dir() / "dvs_run_det_b.mp4";
  RunOptions o = quiet_options();
  o.flow_width = 112;
  const RunResult ra = run_stabilizer(c.video, c.log, a, small_flow_model(), o);
  RunOptions serial = o;
  serial.threaded = false;
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const RunResult rb = run_stabilizer(c.video, c.log, b, small_flow_model(), serial);
  cv::setNumThreads(threads);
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

// Runs `make_predictor()` with the sensors fed live and fed a look-ahead early (dvs_run's
// default): the paths and the frames must be the same bits, and the early feed must really let
// the frames out sooner, which the live one cannot (the look-ahead is at least one frame), unless
// `early_applies` is false (horizon lock keeps the live order).
void expect_early_feed_changes_nothing(
    const fs::path& video, const core::SensorLog& log, RunOptions o, const std::string& name,
    bool early_applies,
    const std::function<std::unique_ptr<core::online::VirtualPosePredictor>()>& make_predictor) {
  const fs::path live_out = run_dir() / ("dvs_run_live_" + name + ".mp4");
  const fs::path early_out = run_dir() / ("dvs_run_early_" + name + ".mp4");
  o.feed_sensors_early = false;
  const RunResult live = run_stabilizer(video, log, live_out, make_predictor(), o);
  o.feed_sensors_early = true;
  const RunResult early = run_stabilizer(video, log, early_out, make_predictor(), o);
  ASSERT_EQ(live.frames, static_cast<long>(log.frames.size())) << name;
  ASSERT_EQ(live.virtual_path.size(), early.virtual_path.size()) << name;
  for (std::size_t k = 0; k < live.virtual_path.size(); ++k) {
    const core::Quat& a = live.virtual_path.q[k];
    const core::Quat& b = early.virtual_path.q[k];
    EXPECT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z && a.w == b.w) << name << " frame " << k;
  }
  EXPECT_EQ(live.horizon_frames, early.horizon_frames) << name;
  // A frame fed early is ready when pushed; live, it waits for its look-ahead's frames.
  const core::TimeNs frame_ns = log.frames[1].t_start_ns - log.frames[0].t_start_ns;
  EXPECT_GE(live.max_frames_waiting, make_predictor()->lookahead_ns() / frame_ns) << name;
  if (early_applies) {
    EXPECT_EQ(early.max_frames_waiting, 1) << name;
  } else {
    EXPECT_EQ(early.max_frames_waiting, live.max_frames_waiting) << name;
  }
  const auto fa = read_all(live_out);
  const auto fb = read_all(early_out);
  ASSERT_EQ(fa.size(), fb.size()) << name;
  for (std::size_t k = 0; k < fa.size(); ++k) {
    EXPECT_EQ(cv::norm(fa[k], fb[k], cv::NORM_INF), 0.0) << name << " frame " << k;
  }
}

TEST(RunPipeline, SensorsFedALookAheadEarlyGiveTheLiveOrdersOutput) {
  const Clip ois = make_clip("walking_ois_feed", true);
  RunOptions o = quiet_options();
  o.flow_width = 112;
  expect_early_feed_changes_nothing(ois.video, ois.log, o, "flow_model_ois", true,
                                    small_flow_model);
  const Clip& c = walking_clip();
  expect_early_feed_changes_nothing(c.video, c.log, quiet_options(), "gaussian_1s", true, [] {
    core::smoothing::GaussianOptions g;
    g.max_future_ns = 1'000'000'000;
    return std::make_unique<core::online::GaussianPredictor>(g);
  });
  // Horizon lock's gravity estimate takes in every accelerometer sample that has arrived when a
  // frame leaves (fed early, frames 49-59 of this clip moved by up to 3 levels): it stays live.
  synth::SynthOptions so;
  so.profile = "walking";
  so.seed = 5;
  so.width = 320;
  so.height = 180;
  so.duration_s = 2.0;
  so.scene_fov_scale = 1.5;
  so.gravity_roll_deg = 3.0;
  synth::SynthClip tilted(so, scene());
  const fs::path video = run_dir() / "dvs_run_feed_tilted.mp4";
  write_frames(tilted, so, video);
  RunOptions h = quiet_options();
  h.horizon = core::horizon::HorizonLockOptions{};
  for (std::size_t i = 0; i < tilted.accel().size(); ++i) {
    h.accel.push_back({tilted.log().gyro[i].t_ns, tilted.accel()[i]});
  }
  expect_early_feed_changes_nothing(video, tilted.log(), h, "eis_horizon_lock", false, [] {
    return std::make_unique<core::online::ExponentialPredictor>();
  });
}

TEST(RunPipeline, MismatchedFrameCountFailsWithoutLeavingAnOutput) {
  const Clip& c = walking_clip();
  core::SensorLog shorter = c.log;
  shorter.frames.resize(shorter.frames.size() - 5);
  const fs::path out = run_dir() / "dvs_run_mismatch.mp4";
  fs::remove(out);
  try {
    run_stabilizer(c.video, shorter, out, std::make_unique<core::online::RealPosePredictor>(),
                   quiet_options());
    FAIL() << "expected a frame count error";
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find("mismatched frame count"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(run_dir())) {
    EXPECT_EQ(e.path().filename().string().rfind(".dvs_run_mismatch.dvs-", 0), std::string::npos)
        << "temporary file left: " << e.path();
  }
}

// The walking clip's frames re-muxed with a variable frame rate and an AAC track.
fs::path remux_with(const fs::path& dir, const Clip& c, bool vfr, double audio_s) {
  testing::TestClip t;
  VideoReader r(c.video);
  cv::Mat f;
  std::int64_t ms = 0;
  while (r.read(f)) {
    t.frames.push_back(f.clone());
    t.t_ms.push_back(ms);
    ms += vfr && t.frames.size() % 7 == 0 ? 95 : 33;
  }
  t.audio_s = audio_s;
  const fs::path p = dir / (vfr ? "vfr.mp4" : "audio.mp4");
  write_test_clip(p, t);
  return p;
}

TEST(RunPipeline, VariableFrameRateTimestampsAndAudioSurvive) {
  const Clip& c = walking_clip();
  const auto dir = testing::scratch("run_vfr");
  const fs::path in = remux_with(dir, c, true, 2.0);
  const fs::path out = dir / "out.mp4";
  const RunResult r = run_stabilizer(
      in, c.log, out, std::make_unique<core::online::ExponentialPredictor>(), quiet_options());
  EXPECT_EQ(r.fourcc, "libx264");
  EXPECT_EQ(r.copied_streams, 1);
  const auto t_in = read_frame_times_ns(in);
  const auto t_out = read_frame_times_ns(out);
  EXPECT_EQ(t_out, t_in);  // frame count and every timestamp
  const VideoInfo info = probe_video(out);
  EXPECT_EQ(info.audio_streams, 1);
  const auto a = testing::stream_spans(in);
  const auto b = testing::stream_spans(out);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[1].packets, a[1].packets);
  EXPECT_NEAR(b[1].end_s - b[1].start_s, a[1].end_s - a[1].start_s, 1e-3);
  EXPECT_NEAR(b[0].end_s - b[0].start_s, a[0].end_s - a[0].start_s, 0.034);  // within a frame
  fs::remove_all(dir);
}

TEST(RunPipeline, APartialRunTrimsTheCopiedAudioToItsFrames) {
  const Clip& c = walking_clip();
  const auto dir = testing::scratch("run_partial");
  const fs::path in = remux_with(dir, c, false, 2.0);
  RunOptions o = quiet_options();
  o.first_frame = 10;
  o.frame_count = 30;
  const RunResult r = run_stabilizer(in, c.log, dir / "out.mp4",
                                     std::make_unique<core::online::RealPosePredictor>(), o);
  EXPECT_EQ(r.frames, 30);
  const auto t = read_frame_times_ns(dir / "out.mp4");
  ASSERT_EQ(t.size(), 30u);
  EXPECT_EQ(t.back(), 29 * 33000000LL);  // the input's spacing, starting at 0
  const auto b = testing::stream_spans(dir / "out.mp4");
  ASSERT_EQ(b.size(), 2u);
  // Audio from the first frame's time to the end of the last frame (within an AAC packet).
  EXPECT_NEAR(b[1].start_s, 0.0, 0.03);
  EXPECT_NEAR(b[1].end_s, 30 * 0.033, 0.03);
  fs::remove_all(dir);
}

TEST(RunPipeline, TenBitInputGivesTenBitOutput) {
  const Clip& c = walking_clip();
  const auto dir = testing::scratch("run_10bit");
  {
    EncodeOptions eo;
    eo.pix_fmt = "yuv420p10le";
    eo.crf = 0;
    eo.preset = "ultrafast";
    VideoWriter w(dir / "deep.mkv", {320, 180}, 30.0, eo);
    VideoReader r(c.video);
    cv::Mat f;
    while (r.read(f))
      w.write(f);
    w.close();
  }
  ASSERT_EQ(probe_video(dir / "deep.mkv").bit_depth, 10);
  const RunResult r =
      run_stabilizer(dir / "deep.mkv", c.log, dir / "out.mkv",
                     std::make_unique<core::online::ExponentialPredictor>(), quiet_options());
  EXPECT_EQ(r.pix_fmt, "yuv420p10le");
  EXPECT_EQ(r.frames, static_cast<long>(c.log.frames.size()));
  const VideoInfo out = probe_video(dir / "out.mkv");
  EXPECT_EQ(out.bit_depth, 10);
  // The picture is the 8-bit run's, up to the extra precision.
  const RunResult r8 =
      run_stabilizer(c.video, c.log, dir / "out8.mkv",
                     std::make_unique<core::online::ExponentialPredictor>(), quiet_options());
  const auto a = read_all(dir / "out.mkv");
  const auto b = read_all(dir / "out8.mkv");
  ASSERT_EQ(a.size(), b.size());
  cv::Mat diff;
  cv::absdiff(a[a.size() / 2], b[b.size() / 2], diff);
  EXPECT_LT(cv::mean(diff)[0], 2.0);
  EXPECT_EQ(r8.pix_fmt, "yuv420p");
  fs::remove_all(dir);
}

TEST(RunPipeline, AnImageSequenceIsAVideoSource) {
  const Clip& c = walking_clip();
  const auto dir = testing::scratch("run_images");
  std::vector<fs::path> files;
  {
    VideoReader r(c.video);
    cv::Mat f;
    while (r.read(f)) {
      files.push_back(dir / ("frame-" + std::to_string(files.size()) + ".jpg"));
      cv::imwrite(files.back().string(), f);
    }
  }
  const RunResult r =
      run_stabilizer(VideoSource::image_sequence(files, 30.0), c.log, dir / "out.mp4",
                     std::make_unique<core::online::ExponentialPredictor>(), quiet_options());
  EXPECT_EQ(r.frames, static_cast<long>(files.size()));
  const auto t = read_frame_times_ns(dir / "out.mp4");
  ASSERT_EQ(t.size(), files.size());
  EXPECT_NEAR(static_cast<double>(t.back()), (files.size() - 1) * 1e9 / 30.0, 1e6);
  fs::remove_all(dir);
}

TEST(RunPipeline, RefusesAnOutputThatIsTheInputBeforeDoingAnything) {
  const Clip& c = walking_clip();
  const auto dir = testing::scratch("run_refuse");
  fs::copy_file(c.video, dir / "in.mp4");
  const std::string before = [&] {
    std::ifstream f(dir / "in.mp4", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }();
  RunOptions o = quiet_options();
  EXPECT_THROW(run_stabilizer(dir / "in.mp4", c.log, dir / "in.mp4",
                              std::make_unique<core::online::RealPosePredictor>(), o),
               core::OutputRefused);
  o.path_csv = dir / "in.mp4";
  EXPECT_THROW(run_stabilizer(dir / "in.mp4", c.log, dir / "out.mp4",
                              std::make_unique<core::online::RealPosePredictor>(), o),
               core::OutputRefused);
  o.path_csv.clear();
  o.encode.overwrite = core::Overwrite::kRefuse;
  std::ofstream(dir / "old.mp4") << "old";
  EXPECT_THROW(run_stabilizer(dir / "in.mp4", c.log, dir / "old.mp4",
                              std::make_unique<core::online::RealPosePredictor>(), o),
               core::OutputRefused);
  const std::string after = [&] {
    std::ifstream f(dir / "in.mp4", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }();
  EXPECT_EQ(before, after);
  EXPECT_FALSE(fs::exists(dir / "out.mp4"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dvs::video

namespace dvs::video {
namespace {

// A fisheye clip (the action-camera fixture profile) held 3 degrees crooked, through the whole
// pipeline with --lens and --horizon-lock's options: every frame is locked, every vertex
// converges, and the output's image motion is below the pinhole-assumed run's.
TEST(RunPipeline, FisheyeClipWithLensAndHorizonLock) {
  synth::SynthOptions o;
  o.profile = "walking";
  o.seed = 4;
  o.width = 320;
  o.height = 180;
  o.duration_s = 2.0;
  o.scene_fov_scale = 1.5;
  o.gravity_roll_deg = 3.0;
  o.lens = core::read_lens_profile(std::string(DVS_TEST_DATA_DIR) + "/lens/action_cam_wide_4k.json")
               .lens_for_frame(o.width, o.height);
  synth::SynthClip clip(o, scene());
  const fs::path video = run_dir() / "dvs_run_fisheye.mp4";
  write_frames(clip, o, video);
  RunOptions lens_run = quiet_options();
  lens_run.zoom = 1.35;
  lens_run.lens = clip.lens();
  lens_run.lens_output = core::LensOutput::kSameLens;
  lens_run.horizon = core::horizon::HorizonLockOptions{};
  for (std::size_t i = 0; i < clip.accel().size(); ++i) {
    lens_run.accel.push_back({clip.log().gyro[i].t_ns, clip.accel()[i]});
  }
  const fs::path out_lens = run_dir() / "dvs_run_fisheye_lens.mp4";
  const RunResult r =
      run_stabilizer(video, clip.log(), out_lens,
                     std::make_unique<core::online::ExponentialPredictor>(), lens_run);
  ASSERT_EQ(r.frames, clip.frame_count());
  EXPECT_EQ(r.horizon_frames, r.frames);
  EXPECT_EQ(r.mesh_unconverged, 0);
  double worst_roll = 0.0;
  for (std::size_t k = 30; k < r.virtual_path.q.size(); ++k) {
    worst_roll = std::max(
        worst_roll, std::abs(core::horizon::camera_roll(r.virtual_path.q[k], clip.up_world())));
  }
  EXPECT_LT(worst_roll * 180 / M_PI, 0.5);

  RunOptions pinhole_run = quiet_options();
  pinhole_run.zoom = 1.35;
  const fs::path out_pin = run_dir() / "dvs_run_fisheye_pinhole.mp4";
  run_stabilizer(video, clip.log(), out_pin, std::make_unique<core::online::ExponentialPredictor>(),
                 pinhole_run);
  ImageMotionOptions mo;
  mo.pixel_scale = 1.35;
  const ImageMotion m_lens = measure_image_motion(VideoSource(out_lens), mo);
  const ImageMotion m_pin = measure_image_motion(VideoSource(out_pin), mo);
  std::printf(
      "fisheye clip, HF image motion: through the lens %.3f px, pinhole assumed %.3f px; "
      "roll after 1 s within %.3f deg\n",
      m_lens.hf_rms_px, m_pin.hf_rms_px, worst_roll * 180 / M_PI);
  EXPECT_LT(m_lens.hf_rms_px, m_pin.hf_rms_px);
}

}  // namespace
}  // namespace dvs::video

namespace dvs::video {
namespace {

// The clip's log cut to the frames, as a camera's log is: its first sample at the first frame's
// first row (unless `keep_start`), its last at the last frame's last row (the accelerometer cut
// alike).
struct CutLog {
  core::SensorLog log;
  std::vector<core::horizon::AccelSample> accel;
};
CutLog cut_to_the_frames(const synth::SynthClip& clip, bool keep_start = false) {
  const core::SensorLog& full = clip.log();
  const core::TimeNs from = keep_start ? full.gyro.front().t_ns : full.frames.front().t_start_ns;
  const core::TimeNs to = full.frames.back().t_start_ns + full.frames.back().readout_ns;
  CutLog c;
  c.log = full;
  c.log.gyro.clear();
  for (std::size_t i = 0; i < full.gyro.size(); ++i) {
    if (full.gyro[i].t_ns >= from && full.gyro[i].t_ns <= to) {
      c.log.gyro.push_back(full.gyro[i]);
      c.accel.push_back({full.gyro[i].t_ns, clip.accel()[i]});
    }
  }
  return c;
}

double step_deg(const core::Quat& a, const core::Quat& b) {
  return core::angle_between(a, b) * 180.0 / M_PI;
}

// A gyro log that ends with the video, as every camera's does (and starts with it): every frame
// is written at a 1 s look-ahead by each predictor, the look-ahead shrinking over the last
// second; 90 fps, so that the last second's frames are more than the stabilizer's 64 pending
// frames. Where the look-ahead starts to shrink the virtual path (crop limit off, so that it is
// the predictor's own) moves by no more than it does inside the clip, and over the shrinking
// second by at most twice that. With the log cut at the end only, every frame before the
// look-ahead shrinks is the same bits as with the whole log.
TEST(RunPipeline, ALogThatEndsWithTheVideoGivesEveryFrameAtEachPredictor) {
  synth::SynthOptions so;
  so.profile = "walking";
  so.seed = 11;
  so.width = 320;
  so.height = 180;
  so.fps = 90.0;
  so.readout_ms = 10.0;
  so.duration_s = 3.0;
  so.scene_fov_scale = 1.5;
  so.gravity_roll_deg = 3.0;
  synth::SynthClip clip(so, scene());
  const fs::path video = run_dir() / "dvs_run_cut_log.mp4";
  write_frames(clip, so, video);
  const CutLog cut = cut_to_the_frames(clip);
  const CutLog end_cut = cut_to_the_frames(clip, true);
  CutLog whole{clip.log(), {}};
  for (std::size_t i = 0; i < clip.log().gyro.size(); ++i) {
    whole.accel.push_back({clip.log().gyro[i].t_ns, clip.accel()[i]});
  }
  const long frames = clip.frame_count();
  ASSERT_GT(frames, 200);
  const std::string weights = std::string(DVS_SOURCE_DIR) + "/weights/";
  struct Case {
    std::string name;
    std::function<std::unique_ptr<core::online::VirtualPosePredictor>()> make;
    bool horizon = false;
  };
  core::smoothing::ExponentialOptions eis;
  eis.lookahead_ns = 1'000'000'000;
  const std::vector<Case> cases{
      {"learned",
       [&] { return core::online::LearnedPredictor::load(weights + "dvs_default.dvsw", true); }},
      {"learned_gaussian_base",
       [&] { return core::online::LearnedPredictor::load(weights + "dvs_gauss1s.dvsw", true); }},
      {"gaussian_1s",
       [] {
         core::smoothing::GaussianOptions g;
         g.sigma_ns = 500'000'000;
         g.max_future_ns = 1'000'000'000;
         return std::make_unique<core::online::GaussianPredictor>(g);
       }},
      {"exponential_1s", [&] { return std::make_unique<core::online::ExponentialPredictor>(eis); }},
      {"horizon_lock_1s", [&] { return std::make_unique<core::online::ExponentialPredictor>(eis); },
       true},
  };
  for (const Case& c : cases) {
    RunOptions o = quiet_options();
    o.limit_to_crop = false;
    if (c.horizon) {
      o.horizon = core::horizon::HorizonLockOptions{};
      o.accel = cut.accel;
    }
    const fs::path out = run_dir() / ("dvs_run_cut_log_" + c.name + ".mp4");
    const core::TimeNs lookahead = c.make()->lookahead_ns();
    const RunResult r = run_stabilizer(video, cut.log, out, c.make(), o);
    ASSERT_EQ(r.frames, frames) << c.name;
    EXPECT_EQ(static_cast<long>(read_frame_times_ns(out).size()), frames) << c.name;
    long shrunk = 0;
    for (const auto& f : cut.log.frames) {
      shrunk += f.centre_ns() + lookahead > cut.log.gyro.back().t_ns ? 1 : 0;
    }
    EXPECT_EQ(r.frames_without_full_lookahead, shrunk) << c.name;
    if (c.horizon) {
      EXPECT_EQ(r.horizon_frames, frames) << c.name;
    }
    const auto& v = r.virtual_path.q;
    const auto first_shrunk = static_cast<std::size_t>(frames - shrunk);
    double inside = 0.0;
    for (std::size_t k = 30; k + 10 < first_shrunk; ++k) {
      inside = std::max(inside, step_deg(v[k], v[k + 1]));
    }
    double at_start = 0.0, over_end = 0.0;
    for (std::size_t k = first_shrunk - 5; k + 1 < v.size(); ++k) {
      (k < first_shrunk + 5 ? at_start : over_end) =
          std::max(k < first_shrunk + 5 ? at_start : over_end, step_deg(v[k], v[k + 1]));
    }
    std::printf(
        "%s: %ld frames, the last %ld with a shrinking look-ahead; largest step %.4f deg "
        "inside, %.4f where it starts shrinking, %.4f over the rest\n",
        c.name.c_str(), r.frames, shrunk, inside, at_start, over_end);
    EXPECT_LT(at_start, inside) << c.name;
    EXPECT_LT(over_end, 2.0 * inside) << c.name;

    const auto path_with = [&](const CutLog& l, const std::string& tag) {
      RunOptions lo = o;
      if (c.horizon) {
        lo.accel = l.accel;
      }
      return run_stabilizer(video, l.log, run_dir() / ("dvs_run_" + tag + "_" + c.name + ".mp4"),
                            c.make(), lo)
          .virtual_path.q;
    };
    const auto ends = path_with(end_cut, "end_cut");
    const auto full = path_with(whole, "whole_log");
    long same = 0;
    while (same < frames && ends[same].x == full[same].x && ends[same].y == full[same].y &&
           ends[same].z == full[same].z && ends[same].w == full[same].w) {
      ++same;
    }
    long end_shrunk = 0;
    for (const auto& f : end_cut.log.frames) {
      end_shrunk += f.centre_ns() + lookahead > end_cut.log.gyro.back().t_ns ? 1 : 0;
    }
    std::printf(
        "%s, log cut at the end only: the first %ld frames are the whole log's bits (%ld "
        "covered)\n",
        c.name.c_str(), same, frames - end_shrunk);
    // (At least: the learned model's soft threshold can keep a step at zero a little longer.)
    EXPECT_GE(same, frames - end_shrunk) << c.name;
    EXPECT_LT(same, frames) << c.name;  // the end did change
  }
}

// A real camera's log: the GoPro HERO5's GPMF gyro in karma.mp4 starts 11 ms after the first
// (global-shutter) frame and ends 35 ms after the last. At a 1 s look-ahead every one of the 362
// frames is covered and written, by the online Gaussian and by the learned model on its base.
TEST(RunPipeline, AGoProLogThatEndsWithTheVideoGivesEveryFrameAtAOneSecondLookAhead) {
  const VideoRecording vr =
      open_video_recording(std::string(DVS_TEST_DATA_DIR) + "/gopro-gpmf/karma.mp4");
  const core::SensorLog& log = vr.recording.log;
  ASSERT_EQ(log.frames.size(), 362u);
  ASSERT_GT(log.gyro.front().t_ns, log.frames.front().t_start_ns);  // it does start late
  const core::online::FrameCoverage c =
      core::online::frame_coverage(log.frames, log.gyro, 1'000'000'000);
  EXPECT_TRUE(c.complete()) << c.describe();
  EXPECT_GT(c.shrunk_lookahead, 20u);
  RunOptions o = quiet_options();
  o.encode.crf = 30;
  const std::vector<std::function<std::unique_ptr<core::online::VirtualPosePredictor>()>> makers{
      [] {
        core::smoothing::GaussianOptions g;
        g.sigma_ns = 500'000'000;
        g.max_future_ns = 1'000'000'000;
        return std::make_unique<core::online::GaussianPredictor>(g);
      },
      [] {
        return core::online::LearnedPredictor::load(
            std::string(DVS_SOURCE_DIR) + "/weights/dvs_gauss1s.dvsw", true);
      }};
  for (std::size_t i = 0; i < makers.size(); ++i) {
    const fs::path out = run_dir() / ("dvs_run_karma_" + std::to_string(i) + ".mp4");
    const RunResult r = run_stabilizer(vr.source, log, out, makers[i](), o);
    EXPECT_EQ(r.frames, 362) << i;
    EXPECT_EQ(read_frame_times_ns(out).size(), 362u) << i;
    // Those, and frame 0, whose centre lies before the log (its pose the first one, held).
    EXPECT_EQ(r.frames_without_full_lookahead, static_cast<long>(c.shrunk_lookahead) + 1) << i;
  }
}

}  // namespace
}  // namespace dvs::video
