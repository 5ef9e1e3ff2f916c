#include "dvs/core/model/stab_model.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "dvs/core/online/virtual_pose_predictor.hpp"
#include "dvs/core/smoothing/baselines.hpp"
#include "dvs/core/training/synthetic.hpp"
#include "dvs/engine/io/weights_file.hpp"

namespace dvs::core::model {
namespace {

engine::nn::NetworkConfig tiny_config(int flow_h, int flow_w) {
  engine::nn::NetworkConfig c = network_config_for_flow(flow_h, flow_w);
  c.lstm_hidden = {16, 16};
  c.fc_hidden = 16;
  c.code = 8;
  return c;
}

// 3 s of synthetic motion with 16x16 flows, for the models of tiny_config(16, 16).
training::TrainSequence flow_sequence() {
  training::SyntheticOptions so;
  so.seconds = 3.0;
  so.flow_w = 16;
  so.flow_h = 16;
  return training::synthetic_sequence(so);
}

TEST(ModelConfig, ReferenceFlowSizeGivesTheReferenceEncoder) {
  const engine::nn::NetworkConfig c = network_config_for_flow(270, 480);
  EXPECT_EQ(c.conv_channels, (std::vector<int>{8, 16, 32, 64, 128}));
  EXPECT_EQ(c.encoder_features(), 128);
  const engine::nn::NetworkConfig s = network_config_for_flow(68, 120);
  EXPECT_EQ(s.conv_channels.size(), 4u);
  EXPECT_EQ(s.encoder_features(), 64);
}

TEST(ModelHeader, RoundTripsAndDefaults) {
  ModelOptions o;
  o.use_flow = false;
  o.history.step_ns = 33'000'000;
  const ModelOptions back = model_options_from_header(model_header(o));
  EXPECT_FALSE(back.use_flow);
  EXPECT_EQ(back.history.step_ns, 33'000'000);
  EXPECT_TRUE(model_options_from_header({}).use_flow);
  EXPECT_THROW(model_options_from_header({{"model.step_ns", "fast"}}), std::invalid_argument);
}

// The Gaussian base travels as two keys that come together; files without them have none.
TEST(ModelHeader, CarriesTheGaussianBase) {
  ModelOptions o;
  EXPECT_FALSE(model_options_from_header(model_header(o)).base.has_value());
  EXPECT_EQ(model_header(o).count("model.base_sigma_ns"), 0u);  // old files stay as they were
  o.base = ModelOptions::GaussianBase{300'000'000, 800'000'000};
  const ModelOptions back = model_options_from_header(model_header(o));
  ASSERT_TRUE(back.base.has_value());
  EXPECT_EQ(back.base->sigma_ns, 300'000'000);
  EXPECT_EQ(back.base->lookahead_ns, 800'000'000);
  auto h = model_header(o);
  h.erase("model.base_lookahead_ns");
  EXPECT_THROW(model_options_from_header(h), std::invalid_argument);
  h = model_header(o);
  h["model.base_sigma_ns"] = "0";
  EXPECT_THROW(model_options_from_header(h), std::invalid_argument);
  h = model_header(o);
  h["model.base_lookahead_ns"] = "-1";
  EXPECT_THROW(model_options_from_header(h), std::invalid_argument);
}

// The inference soft threshold travels in the file (bit-exact), files without it get the
// reference's, and a malformed or out-of-range value is refused with the key named.
TEST(ModelHeader, CarriesTheInferenceSoftThreshold) {
  ModelOptions o;
  o.output.soft_threshold = 0.0012345678901234567;
  EXPECT_EQ(model_options_from_header(model_header(o)).output.soft_threshold,
            o.output.soft_threshold);
  EXPECT_EQ(model_options_from_header({}).output.soft_threshold, kReferenceSoftThreshold);
  o.output.soft_threshold = 0.0;
  EXPECT_EQ(model_options_from_header(model_header(o)).output.soft_threshold, 0.0);
  for (const char* bad : {"-0.001", "0.5", "nan", "1e-3x", ""}) {
    try {
      model_options_from_header({{"model.soft_threshold", bad}});
      ADD_FAILURE() << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("model.soft_threshold"), std::string::npos) << bad;
    }
  }
}

TEST(FlowInput, NormalizesXByWidthAndYByHeight) {
  // A constant flow of (48, 27) px on a 480x270 image is 0.1 of each side.
  const int sw = 480, sh = 270, w = 12, h = 9;
  std::vector<float> fwd(2 * sw * sh), bwd(2 * sw * sh);
  for (int i = 0; i < sw * sh; ++i) {
    fwd[2 * i] = 48.0f;
    fwd[2 * i + 1] = 27.0f;
    bwd[2 * i] = -24.0f;
    bwd[2 * i + 1] = (i % 2 == 0) ? 2e10f : 0.0f;  // Middlebury unknown counts as 0
  }
  std::vector<float> out(4 * w * h);
  flow_input(fwd, bwd, sw, sh, w, h, out);
  const int plane = w * h;
  for (int i = 0; i < plane; ++i) {
    EXPECT_NEAR(out[i], 0.1f, 1e-6);
    EXPECT_NEAR(out[plane + i], 0.1f, 1e-6);
    EXPECT_NEAR(out[2 * plane + i], -0.05f, 1e-6);
    EXPECT_NEAR(out[3 * plane + i], 0.0f, 1e-6);
  }
  std::vector<float> wrong(7);
  EXPECT_THROW(flow_input(fwd, bwd, sw, sh, w, h, wrong), std::invalid_argument);
}

TEST(PoseFeatures, RealThenVirtualAndFallbackToReal) {
  training::SyntheticOptions so;
  so.seconds = 2.0;
  const training::TrainSequence seq = training::synthetic_sequence(so);
  PoseQueue empty(4);
  HistoryParams hp;
  std::vector<float> f(pose_feature_count(hp));
  ASSERT_EQ(f.size(), 92u);
  const TimeNs t = 1'000'000'000;
  const HistoryStatus st = pose_features(seq.real, empty, t, hp, f);
  EXPECT_TRUE(st.complete());
  EXPECT_EQ(st.virtual_from_real, 2);
  // Virtual poses fall back to the real ones: v₋₁ equals r₋₁ (index 9), which relative to the
  // anchor A = q_r(T − Δ) is the identity.
  for (int c = 0; c < 4; ++c) {
    EXPECT_NEAR(f[88 + c], f[4 * 9 + c], 1e-6);
    EXPECT_NEAR(f[36 + c], c == 3 ? 1.0f : 0.0f, 1e-6);
  }
}

TEST(OnlineModel, StepsFeedTheVirtualQueueAndKeepUnitOutputs) {
  const training::TrainSequence seq = flow_sequence();
  for (bool use_flow : {true, false}) {
    auto net = std::make_unique<engine::nn::Network>(tiny_config(16, 16));
    net->init(3);
    ModelOptions mo;
    mo.use_flow = use_flow;
    OnlineModel m(std::move(net), mo);
    for (std::size_t k = 15; k < 40; ++k) {
      const TimeNs t = seq.frame_times[k];
      const Quat prev = virtual_pose_at(m.virtual_poses(), seq.real, t - mo.history.step_ns).q;
      const OnlineModel::Step s = m.step(
          seq.real, t, use_flow ? std::span<const float>(seq.flows[k]) : std::span<const float>());
      EXPECT_NEAR(norm(s.delta), 1.0, 1e-9);
      EXPECT_NEAR(norm(s.virtual_pose), 1.0, 1e-9);
      EXPECT_EQ(m.virtual_poses().back().t_ns, t);
      // The output step: V_k = Δq ⊗ q_v(T − Δ), fed back into the queue.
      EXPECT_NEAR(angle_between(s.virtual_pose, s.delta * prev), 0.0, 1e-9);
    }
    if (use_flow) {
      const std::vector<float> short_flow(seq.flows[41].size() - 1, 0.0f);
      EXPECT_THROW(m.step(seq.real, seq.frame_times[41], short_flow), std::invalid_argument);
    }
  }
}

// With a Gaussian base the step applies to the previous virtual pose carried by the smoother's own
// step, V(T − Δ) ⊗ G(T − Δ)* ⊗ G(T), and the predictor's look-ahead and history grow by the
// base's.
TEST(OnlineModel, AGaussianBaseTakesThePreviousVirtualPosesPlace) {
  const training::TrainSequence seq = flow_sequence();
  auto net = std::make_unique<engine::nn::Network>(tiny_config(16, 16));
  net->init(3);
  ModelOptions mo;
  mo.base = ModelOptions::GaussianBase{200'000'000, 600'000'000};
  smoothing::GaussianOptions g;
  g.sigma_ns = 200'000'000;
  g.max_future_ns = 600'000'000;
  OnlineModel m(std::move(net), mo);
  double from_prev = 0.0;
  for (std::size_t k = 15; k < 40; ++k) {
    const TimeNs t = seq.frame_times[k];
    const Quat prev = virtual_pose_at(m.virtual_poses(), seq.real, t - mo.history.step_ns).q;
    const OnlineModel::Step s = m.step(seq.real, t, seq.flows[k]);
    const auto fn = [&](TimeNs u) { return seq.real.at(u).q; };
    const Quat carried = prev *
                         conjugate(smoothing::gaussian_smoothed(fn, t - mo.history.step_ns, g)) *
                         smoothing::gaussian_smoothed(fn, t, g);
    EXPECT_NEAR(angle_between(s.virtual_pose, s.delta * carried), 0.0, 1e-9) << k;
    EXPECT_EQ(m.virtual_poses().back().t_ns, t);
    from_prev = std::max(from_prev, angle_between(s.virtual_pose, s.delta * prev));
  }
  EXPECT_GT(from_prev, 1e-4);  // the base moves the pose the step applies to

  auto net_b = std::make_unique<engine::nn::Network>(tiny_config(16, 16));
  net_b->init(3);
  const online::LearnedPredictor p(OnlineModel(std::move(net_b), mo));
  EXPECT_EQ(p.lookahead_ns(), 600'000'000);  // the base's, above the window's 400 ms
  ModelOptions plain;
  auto net_c = std::make_unique<engine::nn::Network>(tiny_config(16, 16));
  net_c->init(3);
  const online::LearnedPredictor q(OnlineModel(std::move(net_c), plain));
  EXPECT_EQ(q.lookahead_ns(), 400'000'000);
  EXPECT_EQ(p.history_ns() - q.history_ns(), 3 * 200'000'000 + g.step_ns);
}

// An empty flow is the zero input (a frame without a pair), so a residual model reads zeros there
// too rather than minus the rotation's flow.
TEST(OnlineModel, AnEmptyFlowIsZeros) {
  const training::TrainSequence seq = flow_sequence();
  auto net_a = std::make_unique<engine::nn::Network>(tiny_config(16, 16));
  auto net_b = std::make_unique<engine::nn::Network>(tiny_config(16, 16));
  net_a->init(3);
  net_b->init(3);
  OnlineModel a(std::move(net_a), ModelOptions{});
  OnlineModel b(std::move(net_b), ModelOptions{});
  const std::vector<float> zeros(seq.flows[20].size(), 0.0f);
  for (std::size_t k = 15; k < 25; ++k) {
    const Quat qa = a.step(seq.real, seq.frame_times[k], {}).virtual_pose;
    const Quat qb = b.step(seq.real, seq.frame_times[k], zeros).virtual_pose;
    EXPECT_EQ(qa.x, qb.x);
    EXPECT_EQ(qa.w, qb.w);
  }
}

TEST(OnlineModel, SensorOnlyIgnoresTheEncoderAndLoadsFromAWeightFile) {
  auto net = std::make_unique<engine::nn::Network>(tiny_config(16, 16));
  net->init(5);
  ModelOptions mo;
  mo.use_flow = false;
  const auto path = std::filesystem::temp_directory_path() /
                    ("dvs_model_test_" + std::to_string(::getpid()) + ".dvsw");
  engine::io::save_weights(path.string(), engine::io::network_weights(*net, model_header(mo)));
  OnlineModel a(std::move(net), mo);
  OnlineModel b = OnlineModel::load(path.string());
  std::filesystem::remove(path);
  EXPECT_FALSE(b.options().use_flow);
  training::SyntheticOptions so;
  const training::TrainSequence seq = training::synthetic_sequence(so);
  for (std::size_t k = 15; k < 25; ++k) {
    const Quat qa = a.step(seq.real, seq.frame_times[k]).virtual_pose;
    const Quat qb = b.step(seq.real, seq.frame_times[k]).virtual_pose;
    EXPECT_NEAR(angle_between(qa, qb), 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace dvs::core::model
