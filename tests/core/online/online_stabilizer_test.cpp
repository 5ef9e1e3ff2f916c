#include "dvs/core/online/online_stabilizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/smoothing/baselines.hpp"
#include "dvs/core/smoothing/path_quality.hpp"

namespace dvs::core::online {
namespace {

constexpr TimeNs kMs = 1'000'000;

// A shaky rotation: a few sinusoids per axis, sampled at `hz`.
std::vector<GyroSample> shaky_gyro(double seconds, double hz) {
  std::vector<GyroSample> g;
  const auto n = static_cast<int>(seconds * hz);
  for (int i = 0; i < n; ++i) {
    const double t = i / hz;
    GyroSample s;
    s.t_ns = static_cast<TimeNs>(std::llround(t * 1e9));
    s.omega = {0.3 * std::sin(2 * M_PI * 1.3 * t) + 0.05 * std::sin(2 * M_PI * 9.0 * t),
               0.2 * std::cos(2 * M_PI * 0.7 * t) + 0.04 * std::sin(2 * M_PI * 11.0 * t),
               0.1 * std::sin(2 * M_PI * 2.1 * t)};
    g.push_back(s);
  }
  return g;
}

std::vector<FrameTiming> frames_between(TimeNs from, TimeNs to, TimeNs period, TimeNs readout) {
  std::vector<FrameTiming> f;
  for (TimeNs t = from; t + readout < to; t += period) {
    f.push_back({t, 10 * kMs, readout});
  }
  return f;
}

OnlineOptions small_options(RotationPipeline p) {
  OnlineOptions o;
  o.intrinsics = {252.0, 252.0, 160.0, 90.0, 320, 180};
  o.mesh.rows = 6;
  o.mesh.cols = 8;
  o.mesh.zoom = 1.1;
  o.pipeline = p;
  o.gyro_capacity = 1024;  // 5 s at 200 Hz: the stream below is 4x longer
  o.ois_capacity = 1024;
  return o;
}

// Feeds the streams in arrival order: a frame is known once its readout has ended.
std::vector<FrameOutput> run(OnlineStabilizer& s, const std::vector<GyroSample>& gyro,
                             const std::vector<FrameTiming>& frames, std::size_t* max_pending) {
  std::vector<FrameOutput> out;
  std::size_t next_frame = 0;
  for (const auto& g : gyro) {
    while (next_frame < frames.size() &&
           frames[next_frame].t_start_ns + frames[next_frame].readout_ns <= g.t_ns) {
      s.push_frame(frames[next_frame++]);
    }
    s.push_gyro(g);
    while (auto r = s.pop()) {
      // Released only once the gyro covers centre + look-ahead.
      EXPECT_GE(g.t_ns, r->timing.centre_ns() + s.predictor().lookahead_ns());
      out.push_back(std::move(*r));
    }
    if (max_pending) {
      *max_pending = std::max(*max_pending, s.pending_frames());
    }
  }
  s.finish();
  while (auto r = s.pop()) {
    out.push_back(std::move(*r));
  }
  return out;
}

TEST(OnlineStabilizer, MatchesTheOfflinePipelineWithBoundedQueues) {
  const auto gyro = shaky_gyro(20.0, 200.0);
  const auto frames = frames_between(500 * kMs, 19'000 * kMs, 33'333'333, 20 * kMs);
  OnlineStabilizer s(small_options(RotationPipeline::kFloat),
                     std::make_unique<ExponentialPredictor>());
  std::size_t max_pending = 0;
  const auto out = run(s, gyro, frames, &max_pending);
  ASSERT_EQ(out.size(), frames.size());
  // About 400 ms of frames wait at 30 fps, never the whole video.
  EXPECT_LE(max_pending, 16u);
  EXPECT_GE(max_pending, 12u);

  const auto track = OrientationTrack::from_gyro(gyro);
  const smoothing::OrientationFn real = [&](TimeNs t) { return track.at(t).q; };
  std::vector<TimeNs> centres;
  for (const auto& f : frames)
    centres.push_back(f.centre_ns());
  const auto offline = smoothing::causal_exponential_path(real, centres);
  const OnlineOptions o = small_options(RotationPipeline::kFloat);
  const smoothing::CropLimit limit = crop_limit(o);
  RollingShutterWarp warp(o.intrinsics, o.mesh);
  std::vector<RowPose> rows(static_cast<std::size_t>(o.mesh.rows));
  std::vector<MeshPoint> mesh(warp.vertex_count());
  double max_dev = 0.0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    ASSERT_EQ(out[k].index, static_cast<std::int64_t>(k));
    EXPECT_LT(angle_between(out[k].real_pose, track.at(centres[k]).q), 1e-9);
    const Quat v = limit.limit(offline.q[k], track.at(centres[k]).q);
    EXPECT_LT(angle_between(out[k].virtual_pose, v), 1e-9) << k;
    max_dev = std::max(max_dev, angle_between(out[k].virtual_pose, out[k].real_pose));
    sample_row_poses(track, std::span<const OisSample>{}, frames[k], rows);
    warp.set_frame(rows, v);
    warp.inverse_mesh(mesh);
    for (std::size_t i = 0; i < mesh.size(); ++i) {
      EXPECT_NEAR(out[k].inverse_mesh[i].x, mesh[i].x, 1e-6);
      EXPECT_NEAR(out[k].inverse_mesh[i].y, mesh[i].y, 1e-6);
    }
    EXPECT_EQ(out[k].missing_lookups, 0);
    EXPECT_TRUE(out[k].look_ahead_complete);
  }
  EXPECT_GT(max_dev, 0.01);  // the smoothing did move the camera
}

// The online Gaussian predictor through the stabilizer: each frame waits for its 1 s look-ahead
// (and no longer), and gets the smoother's pose on the whole track, limited to the crop.
TEST(OnlineStabilizer, GaussianPredictorWaitsForItsLookAheadAndMatchesTheSmoother) {
  const auto gyro = shaky_gyro(12.0, 200.0);
  const auto frames = frames_between(1'500 * kMs, 10'500 * kMs, 33'333'333, 20 * kMs);
  smoothing::GaussianOptions g;
  g.sigma_ns = 300 * kMs;
  g.max_future_ns = 1'000 * kMs;
  OnlineStabilizer s(small_options(RotationPipeline::kFloat),
                     std::make_unique<GaussianPredictor>(g));
  EXPECT_EQ(s.predictor().lookahead_ns(), 1'000 * kMs);
  std::size_t max_pending = 0;
  const auto out = run(s, gyro, frames, &max_pending);
  ASSERT_EQ(out.size(), frames.size());
  EXPECT_GE(max_pending, 30u);  // 1 s of frames at 30 fps
  EXPECT_LE(max_pending, 34u);
  const auto track = OrientationTrack::from_gyro(gyro);
  const smoothing::OrientationFn real = [&](TimeNs t) { return track.at(t).q; };
  const OnlineOptions o = small_options(RotationPipeline::kFloat);
  const smoothing::CropLimit limit = crop_limit(o);
  double moved = 0.0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const TimeNs c = frames[k].centre_ns();
    const Quat v = limit.limit(smoothing::gaussian_smoothed(real, c, g), track.at(c).q);
    EXPECT_LT(angle_between(out[k].virtual_pose, v), 1e-9) << k;
    moved = std::max(moved, angle_between(out[k].virtual_pose, out[k].real_pose));
  }
  EXPECT_GT(moved, 0.01);
  g.max_future_ns = -1;  // offline: not a predictor
  EXPECT_THROW(GaussianPredictor{g}, std::invalid_argument);
}

TEST(OnlineStabilizer, FixedPipelineMatchesFloatWithinAHundredthOfAPixel) {
  const auto gyro = shaky_gyro(6.0, 200.0);
  const auto frames = frames_between(500 * kMs, 5'500 * kMs, 33'333'333, 20 * kMs);
  OnlineStabilizer sf(small_options(RotationPipeline::kFloat),
                      std::make_unique<ExponentialPredictor>());
  OnlineStabilizer sq(small_options(RotationPipeline::kFixed),
                      std::make_unique<ExponentialPredictor>());
  const auto a = run(sf, gyro, frames, nullptr);
  const auto b = run(sq, gyro, frames, nullptr);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_LT(angle_between(a[k].virtual_pose, b[k].virtual_pose), 1e-5);
    for (std::size_t i = 0; i < a[k].inverse_mesh.size(); ++i) {
      worst = std::max({worst, std::abs(a[k].inverse_mesh[i].x - b[k].inverse_mesh[i].x),
                        std::abs(a[k].inverse_mesh[i].y - b[k].inverse_mesh[i].y)});
    }
  }
  EXPECT_LT(worst, 0.01);
}

// The fixed pipeline through a fisheye: Q2.30 integration and lookups, then the integer mesh
// through the Q.30 lens (fixed_lens.hpp). Against the float pipeline the bound is the one
// above (the Q2.30 poses' rounding and the fixed integration, < 0.01 px here); the integer lens
// itself adds a few 1e-6 px (tests/core/lens/fixed_lens_test.cpp).
TEST(OnlineStabilizer, FixedPipelineThroughAFisheyeMatchesFloatWithinAHundredthOfAPixel) {
  const auto gyro = shaky_gyro(6.0, 200.0);
  const auto frames = frames_between(500 * kMs, 5'500 * kMs, 33'333'333, 20 * kMs);
  auto with_lens = [](RotationPipeline p) {
    OnlineOptions o = small_options(p);
    o.lens = LensModel::fisheye(o.intrinsics, {0.06, -0.02, 0.01, -0.002});
    return o;
  };
  OnlineStabilizer sf(with_lens(RotationPipeline::kFloat),
                      std::make_unique<ExponentialPredictor>());
  OnlineStabilizer sq(with_lens(RotationPipeline::kFixed),
                      std::make_unique<ExponentialPredictor>());
  OnlineStabilizer pinhole(small_options(RotationPipeline::kFloat),
                           std::make_unique<ExponentialPredictor>());
  const auto a = run(sf, gyro, frames, nullptr);
  const auto b = run(sq, gyro, frames, nullptr);
  const auto c = run(pinhole, gyro, frames, nullptr);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0, lens_effect = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].mesh_unconverged, 0);
    EXPECT_EQ(b[k].mesh_unconverged, 0);
    for (std::size_t i = 0; i < a[k].inverse_mesh.size(); ++i) {
      worst = std::max({worst, std::abs(a[k].inverse_mesh[i].x - b[k].inverse_mesh[i].x),
                        std::abs(a[k].inverse_mesh[i].y - b[k].inverse_mesh[i].y)});
      lens_effect =
          std::max(lens_effect, std::abs(a[k].inverse_mesh[i].x - c[k].inverse_mesh[i].x));
    }
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(lens_effect, 1.0);  // the lens did change the mesh
  // A lens whose intrinsics are not the frame's is refused.
  OnlineOptions bad = with_lens(RotationPipeline::kFloat);
  bad.lens = bad.lens->scaled_to(640, 360);
  EXPECT_THROW(OnlineStabilizer(bad, std::make_unique<ExponentialPredictor>()),
               std::invalid_argument);
}

TEST(OnlineStabilizer, OisSamplesHoldFramesUntilTheReadoutIsCovered) {
  OnlineStabilizer s(small_options(RotationPipeline::kFloat),
                     std::make_unique<RealPosePredictor>());
  s.push_ois({0, 0.0, 0.0});
  for (TimeNs t = 0; t <= 200 * kMs; t += 5 * kMs)
    s.push_gyro({t, {0.0, 0.0, 0.0}});
  s.push_frame({50 * kMs, 0, 20 * kMs});
  EXPECT_FALSE(s.pop().has_value());  // OIS stops at 0, the frame ends at 70 ms
  s.push_ois({100 * kMs, 2.0, -1.0});
  const auto r = s.pop();
  ASSERT_TRUE(r.has_value());
  // Identity rotation: the mesh is the zoomed grid shifted by the lens offset at each row.
  const OnlineOptions o = small_options(RotationPipeline::kFloat);
  const auto& m = r->inverse_mesh;
  const int cols = o.mesh.cols;
  const double y_top = m[0].y;
  const double ox_top = m[0].x - (0.0 - 160.0) / 1.1 - 160.0;
  EXPECT_NEAR(ox_top, 2.0 * 0.5, 0.05);  // lens offset at 50 ms: (1, -0.5)
  EXPECT_NEAR(y_top, (0.0 - 90.0) / 1.1 + 90.0 - 0.5, 0.05);
  EXPECT_GT(m[static_cast<std::size_t>(cols) * 5].x, m[0].x);  // later rows: larger shift
}

// A small untrained model (8x16 flow input, LSTM 8/8, FC 8), seeded.
LearnedPredictor small_learned_predictor(bool use_flow) {
  engine::nn::NetworkConfig cfg = model::network_config_for_flow(8, 16);
  cfg.lstm_hidden = {8, 8};
  cfg.fc_hidden = 8;
  auto net = std::make_unique<engine::nn::Network>(cfg);
  net->init(5);
  model::ModelOptions mo;
  mo.use_flow = use_flow;
  return LearnedPredictor(model::OnlineModel(std::move(net), mo));
}

// The warm-up runs the model on the sensor data before the first frame: with it, the first
// frame's pose is what a model started N steps earlier gives; later settings are refused.
TEST(LearnedPredictor, WarmUpRunsTheModelBeforeTheFirstFrame) {
  const auto track = OrientationTrack::from_gyro(shaky_gyro(4.0, 200.0));
  const auto make = [] { return small_learned_predictor(false); };
  const TimeNs t0 = 2'000 * kMs, step = 40 * kMs;
  LearnedPredictor cold = make(), warm = make(), by_hand = make();
  EXPECT_EQ(warm.warmup_steps(), LearnedPredictor::kDefaultWarmupSteps);
  cold.set_warmup_steps(0);
  warm.set_warmup_steps(5);
  by_hand.set_warmup_steps(0);
  for (int k = 5; k >= 1; --k) {
    by_hand.predict(track, t0 - k * step, {});
  }
  const Quat a = warm.predict(track, t0, {});
  EXPECT_LT(angle_between(a, by_hand.predict(track, t0, {})), 1e-12);
  EXPECT_GT(angle_between(a, cold.predict(track, t0, {})), 1e-9);
  EXPECT_EQ(warm.history_ns(), cold.history_ns() + 5 * step);
  EXPECT_THROW(warm.set_warmup_steps(3), std::logic_error);  // after the first frame
  LearnedPredictor fresh = make();
  EXPECT_THROW(fresh.set_warmup_steps(-1), std::invalid_argument);
}

TEST(OnlineStabilizer, LearnedPredictorRunsSensorOnlyAndWithFlow) {
  for (const bool use_flow : {false, true}) {
    auto p = std::make_unique<LearnedPredictor>(small_learned_predictor(use_flow));
    EXPECT_EQ(p->lookahead_ns(), 400 * kMs);
    EXPECT_EQ(p->uses_flow(), use_flow);
    OnlineStabilizer s(small_options(RotationPipeline::kFloat), std::move(p));
    const auto gyro = shaky_gyro(3.0, 200.0);
    const auto frames = frames_between(500 * kMs, 2'500 * kMs, 33'333'333, 20 * kMs);
    std::vector<float> flow(use_flow ? 4 * 8 * 16 : 0, 0.01f);
    std::size_t f = 0, out = 0;
    for (const auto& g : gyro) {
      while (f < frames.size() && frames[f].t_start_ns + frames[f].readout_ns <= g.t_ns) {
        s.push_frame(frames[f++], flow);
      }
      s.push_gyro(g);
      while (auto r = s.pop()) {
        EXPECT_EQ(r->index, static_cast<std::int64_t>(out++));
        EXPECT_NEAR(norm(r->virtual_pose), 1.0, 1e-9);
        // The crop window inside the frame, whatever the untrained network says.
        EXPECT_LE(smoothing::frame_crop_needed(r->real_pose, r->virtual_pose,
                                               small_options(RotationPipeline::kFloat).intrinsics),
                  1.1 + 2e-5);
      }
    }
    s.finish();
    while (s.pop())
      ++out;
    EXPECT_EQ(out, frames.size());
  }
  // A flow of the wrong size is refused.
  OnlineStabilizer s(
      small_options(RotationPipeline::kFloat),
      std::make_unique<LearnedPredictor>(small_learned_predictor(model::ModelOptions{}.use_flow)));
  std::vector<float> bad(10, 0.0f);
  EXPECT_THROW(s.push_frame({100, 0, 10}, bad), std::invalid_argument);
}

// A gyro log that starts and ends with the frames, as a camera's does: every frame comes out, the
// look-ahead shrinking over the last second, the history over the first. On a constant-rate pan
// the online Gaussian (crop limit off) then still follows the real camera exactly at every frame,
// which it does only when its window keeps to the data: reading the held poses past the end
// (the lookups' clamp) as if the camera had stopped, it lags by hundredths of a radian there.
TEST(OnlineStabilizer, ALogThatEndsWithTheFramesGivesEveryFrameWithTheLookAheadShrunk) {
  std::vector<GyroSample> pan;
  for (int i = 0; i <= 600; ++i) {  // 0 .. 3 s at 200 Hz
    pan.push_back({static_cast<TimeNs>(i) * 5 * kMs, {0.05, 0.3, -0.1}});
  }
  const auto frames = frames_between(0, 3000 * kMs + 1, 33'333'333, 20 * kMs);
  for (const RotationPipeline p : {RotationPipeline::kFloat, RotationPipeline::kFixed}) {
    smoothing::GaussianOptions g;
    g.sigma_ns = 300 * kMs;
    g.max_future_ns = 1000 * kMs;
    OnlineOptions o = small_options(p);
    o.max_deviation_rad = 0.0;
    OnlineStabilizer s(o, std::make_unique<GaussianPredictor>(g));
    const auto out = run(s, pan, frames, nullptr);
    ASSERT_EQ(out.size(), frames.size());
    for (std::size_t k = 0; k < out.size(); ++k) {
      EXPECT_EQ(out[k].index, static_cast<std::int64_t>(k));
      EXPECT_LT(angle_between(out[k].virtual_pose, out[k].real_pose), 1e-6) << k;
      EXPECT_EQ(out[k].look_ahead_complete,
                frames[k].centre_ns() + g.max_future_ns <= pan.back().t_ns)
          << k;
    }
  }
}

// end_sensors(): the log has ended but frames still come (dvs_run at the end of a log that ends
// with the video). Each frame is then ready as it is pushed, so that a 1 s look-ahead at 120 fps
// does not pile 120 frames beyond max_pending_frames (64) waiting for gyro that will never come.
TEST(OnlineStabilizer, EndSensorsReleasesTheFramesAsTheyCome) {
  const auto gyro = shaky_gyro(2.0, 200.0);
  const auto frames = frames_between(0, gyro.back().t_ns, 8'333'333, 5 * kMs);  // 120 fps
  ASSERT_GT(frames.size(), 200u);
  smoothing::ExponentialOptions eis;
  eis.lookahead_ns = 1000 * kMs;
  const auto make = [&] {
    auto s = std::make_unique<OnlineStabilizer>(small_options(RotationPipeline::kFloat),
                                                std::make_unique<ExponentialPredictor>(eis));
    for (const auto& g : gyro) {
      s->push_gyro(g);
    }
    return s;
  };
  auto ended = make();
  ended->end_sensors();
  std::size_t out = 0;
  for (const auto& f : frames) {
    ended->push_frame(f);
    while (auto r = ended->pop()) {
      EXPECT_EQ(r->index, static_cast<std::int64_t>(out++));
    }
    EXPECT_EQ(ended->pending_frames(), 0u);
  }
  EXPECT_EQ(out, frames.size());
  EXPECT_THROW(ended->push_gyro({gyro.back().t_ns + 1, {0, 0, 0}}), std::logic_error);
  EXPECT_THROW(ended->push_ois({gyro.back().t_ns + 1, 0.0, 0.0}), std::logic_error);
  // Without it the frames of the last second wait, and the 65th is refused.
  auto waiting = make();
  EXPECT_THROW(
      {
        for (const auto& f : frames) {
          waiting->push_frame(f);
          while (waiting->pop()) {
          }
        }
      },
      std::length_error);
}

TEST(OnlineStabilizer, RefusesBadInput) {
  OnlineStabilizer s(small_options(RotationPipeline::kFloat),
                     std::make_unique<RealPosePredictor>());
  s.push_gyro({10, {0, 0, 0}});
  EXPECT_THROW(s.push_gyro({10, {0, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(s.push_gyro({20, {NAN, 0, 0}}), std::invalid_argument);
  s.push_frame({100, 0, 10});
  EXPECT_THROW(s.push_frame({100, 0, 10}), std::invalid_argument);
  EXPECT_THROW(OnlineStabilizer(small_options(RotationPipeline::kFloat), nullptr),
               std::invalid_argument);
  OnlineOptions o = small_options(RotationPipeline::kFixed);
  o.max_pending_frames = 2;
  OnlineStabilizer q(o, std::make_unique<RealPosePredictor>());
  q.push_frame({100, 0, 10});
  q.push_frame({200, 0, 10});
  EXPECT_THROW(q.push_frame({300, 0, 10}), std::length_error);
}

TEST(OnlineStabilizer, FinishReleasesFramesWithoutLookAheadAndSaysSo) {
  OnlineStabilizer s(small_options(RotationPipeline::kFixed),
                     std::make_unique<ExponentialPredictor>());
  for (TimeNs t = 0; t <= 300 * kMs; t += 5 * kMs)
    s.push_gyro({t, {0.1, 0.0, 0.0}});
  s.push_frame({100 * kMs, 0, 20 * kMs});
  EXPECT_FALSE(s.pop().has_value());
  s.finish();
  const auto r = s.pop();
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->look_ahead_complete);
  EXPECT_EQ(r->missing_lookups, 0);  // the frame itself is covered
}

}  // namespace
}  // namespace dvs::core::online

namespace dvs::core::online {
namespace {

// A caller that never pops: the push that would overflow is refused with FramesNotTakenError
// naming pop(), the stabilizer is unchanged, and popping then pushing again works.
TEST(OnlineStabilizerContract, FramesNotTakenOutAreAClearErrorNotLostData) {
  for (const auto pipeline : {RotationPipeline::kFloat, RotationPipeline::kFixed}) {
    OnlineOptions o = small_options(pipeline);
    o.gyro_capacity = 200;  // 200 ms at 1 kHz
    OnlineStabilizer s(o, std::make_unique<RealPosePredictor>());
    s.push_frame({100 * kMs, 0, 10 * kMs});  // ready once the gyro reaches 110 ms
    TimeNs t = 0;
    bool refused = false;
    for (; t <= 400 * kMs && !refused; t += kMs) {
      try {
        s.push_gyro({t, {0.1, 0.2, 0.0}});
      } catch (const FramesNotTakenError& e) {
        refused = true;
        EXPECT_NE(std::string(e.what()).find("call pop()"), std::string::npos) << e.what();
      }
    }
    ASSERT_TRUE(refused);
    t -= kMs;  // the refused sample
    // Samples before 100 ms were dropped unneeded; 300 ms is the first push that would drop one
    // the frame needs (the ring then holds 100..299 ms).
    EXPECT_EQ(t, 300 * kMs);
    const auto out = s.pop();
    ASSERT_TRUE(out.has_value());
    EXPECT_EQ(out->missing_lookups, 0);  // its gyro was all there
    EXPECT_TRUE(out->look_ahead_complete);
    EXPECT_NO_THROW(s.push_gyro({t, {0.1, 0.2, 0.0}}));  // the same push, after the pop
  }
}

TEST(OnlineStabilizerContract, TooManyFramesSaysWhetherToPopOrToFeedGyro) {
  OnlineOptions o = small_options(RotationPipeline::kFloat);
  o.max_pending_frames = 2;
  OnlineStabilizer s(o, std::make_unique<RealPosePredictor>());
  s.push_frame({100 * kMs, 0, 10 * kMs});
  s.push_frame({133 * kMs, 0, 10 * kMs});
  // No gyro yet: nothing is ready, the caller must feed the gyro.
  try {
    s.push_frame({166 * kMs, 0, 10 * kMs});
    ADD_FAILURE() << "a third pending frame was accepted";
  } catch (const FramesNotTakenError&) {
    ADD_FAILURE() << "no frame was ready, yet the error says to pop";
  } catch (const std::length_error& e) {
    EXPECT_NE(std::string(e.what()).find("feed the gyro"), std::string::npos) << e.what();
  }
  for (TimeNs t = 0; t <= 150 * kMs; t += kMs)
    s.push_gyro({t, {0.0, 0.1, 0.0}});
  // Both are ready now and were not taken out.
  EXPECT_THROW(s.push_frame({166 * kMs, 0, 10 * kMs}), FramesNotTakenError);
  EXPECT_TRUE(s.pop().has_value());
  EXPECT_NO_THROW(s.push_frame({166 * kMs, 0, 10 * kMs}));
}

}  // namespace
}  // namespace dvs::core::online
