#include "dvs/core/model/input_window.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "dvs/core/online/virtual_pose_predictor.hpp"
#include "dvs/core/training/sequence.hpp"
#include "dvs/core/training/synthetic.hpp"
#include "dvs/engine/io/weights_file.hpp"

namespace dvs::core::training {
namespace {

// The shipped model on a Gaussian base: its header names the base training must respect.
model::ModelOptions gauss1s_options() {
  const auto file =
      engine::io::load_weights(std::string(DVS_SOURCE_WEIGHTS_DIR) + "/dvs_gauss1s.dvsw");
  return model::model_options_from_header(file.header);
}

// What dvs_run would run the model with: the LearnedPredictor it builds from the same options.
online::LearnedPredictor predictor_for(const model::ModelOptions& mo) {
  engine::nn::NetworkConfig cfg = model::network_config_for_flow(8, 16);
  cfg.lstm_hidden = {8, 8};
  cfg.fc_hidden = 8;
  auto net = std::make_unique<engine::nn::Network>(cfg);
  net->init(5);
  online::LearnedPredictor p(model::OnlineModel(std::move(net), mo));
  p.set_warmup_steps(0);  // training's clips start cold
  return p;
}

TEST(InputWindow, AddsTheGaussianBaseToTheHistoryWindow) {
  model::ModelOptions mo;
  const model::InputWindow plain = model::input_window(mo);
  EXPECT_EQ(plain.history_ns, 11 * mo.history.step_ns);  // max(10, 2) + 1 steps
  EXPECT_EQ(plain.lookahead_ns, 10 * mo.history.step_ns);
  mo.base = model::ModelOptions::GaussianBase{500'000'000, 1'000'000'000};
  const model::InputWindow based = model::input_window(mo, 3);
  EXPECT_EQ(based.history_ns, 14 * mo.history.step_ns + 1'505'000'000);  // 3 sigma + one step
  EXPECT_EQ(based.lookahead_ns, 1'000'000'000);
}

// dvs_gauss1s trained on clips chosen by the pose history alone, which lets the base read up to
// ~1.1 s before the track's first sample and ~0.6 s past its last (clamped poses dvs_run never
// feeds it). Every clip chosen with the model's window must lie where dvs_run accepts every
// frame: the track holds the predictor's history behind and its look-ahead ahead of each step.
TEST(InputWindow, ABaseModelNeverTrainsOnAWindowDvsRunWouldRefuse) {
  const model::ModelOptions mo = gauss1s_options();
  ASSERT_TRUE(mo.base.has_value()) << "weights/dvs_gauss1s.dvsw has no Gaussian base";
  const online::LearnedPredictor run = predictor_for(mo);
  SyntheticOptions so;
  so.seconds = 6.0;
  const std::vector<TrainSequence> data = {synthetic_sequence(so)};
  const TrainSequence& seq = data[0];
  const int length = 20;
  const auto clips = clip_starts(data, length, model::input_window(mo), false);
  ASSERT_FALSE(clips.empty());
  for (const ClipRef& c : clips) {
    // The trainer steps from the frame before the clip (its virtual queue) to the clip's last.
    for (int k = c.start - 1; k < c.start + length; ++k) {
      const TimeNs t = seq.frame_times[static_cast<std::size_t>(k)];
      EXPECT_GE(t - run.history_ns(), seq.real.front_time()) << "frame " << k;
      EXPECT_LE(t + run.lookahead_ns(), seq.real.back_time()) << "frame " << k;
    }
  }
  // The history alone (what clip_starts used before) lets in clips the base reads clamped.
  const auto history_only = clip_starts(data, length, mo.history, false);
  EXPECT_GT(history_only.size(), clips.size());
  EXPECT_LT(
      seq.frame_times[static_cast<std::size_t>(history_only.front().start) - 1] - run.history_ns(),
      seq.real.front_time());
}

}  // namespace
}  // namespace dvs::core::training
