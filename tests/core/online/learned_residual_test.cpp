// LearnedPredictor with a residual-flow model (model.flow_input=residual): it subtracts the
// rotation flow of the poses it is given between the previous frame and this one, the same call
// dvs_train makes, so a flow that is exactly that rotation reaches the network as zeros.
#include <gtest/gtest.h>

#include "dvs/core/model/rotation_flow.hpp"
#include "dvs/core/online/virtual_pose_predictor.hpp"
#include "dvs/core/training/synthetic.hpp"

namespace dvs::core::online {
namespace {

constexpr TimeNs kReadout = 20'000'000;

std::unique_ptr<LearnedPredictor> predictor(model::FlowInputKind input) {
  engine::nn::NetworkConfig c = model::network_config_for_flow(16, 16);
  c.lstm_hidden = {16, 16};
  c.fc_hidden = 16;
  c.code = 8;
  auto net = std::make_unique<engine::nn::Network>(c);
  net->init(5);
  model::ModelOptions o;
  o.flow_input = input;
  auto p = std::make_unique<LearnedPredictor>(model::OnlineModel(std::move(net), o));
  p->set_warmup_steps(3);
  return p;
}

training::TrainSequence sequence() {
  training::SyntheticOptions so;
  so.seconds = 3.0;
  so.shake_deg = 2.0;
  so.flow_w = 16;
  so.flow_h = 16;
  return training::synthetic_sequence(so);
}

// The path of frames 15..40, each fed the rotation flow (readout `flow_readout`) of its pair.
std::vector<Quat> path(LearnedPredictor& p, const training::TrainSequence& seq,
                       TimeNs flow_readout) {
  std::vector<Quat> out;
  std::vector<float> flow(4 * 16 * 16);
  for (std::size_t k = 15; k <= 40; ++k) {
    model::rotation_flow(
        seq.real,
        {seq.frame_times[k - 1], seq.frame_times[k], flow_readout, seq.camera.intrinsics()}, 16, 16,
        flow);
    out.push_back(p.predict(seq.real, seq.frame_times[k], flow));
  }
  return out;
}

void expect_same(const std::vector<Quat>& a, const std::vector<Quat>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x, b[i].x);
    EXPECT_EQ(a[i].y, b[i].y);
    EXPECT_EQ(a[i].z, b[i].z);
    EXPECT_EQ(a[i].w, b[i].w);
  }
}

TEST(LearnedResidual, AFlowThatIsTheRotationReachesTheNetworkAsZeros) {
  const training::TrainSequence seq = sequence();
  // Reference: the same network, raw input, no flow at all (zeros).
  auto raw = predictor(model::FlowInputKind::kRaw);
  std::vector<Quat> reference;
  for (std::size_t k = 15; k <= 40; ++k) {
    reference.push_back(raw->predict(seq.real, seq.frame_times[k], {}));
  }
  auto residual = predictor(model::FlowInputKind::kResidual);
  residual->set_frame_camera(seq.camera.intrinsics(), kReadout);
  expect_same(path(*residual, seq, kReadout), reference);

  // The readout counts: the predictor told of no readout leaves the rolling shutter's part.
  auto global = predictor(model::FlowInputKind::kResidual);
  global->set_frame_camera(seq.camera.intrinsics(), 0);
  EXPECT_NE(path(*global, seq, kReadout).back().x, reference.back().x);
  // A raw model sees the flow itself.
  auto raw_fed = predictor(model::FlowInputKind::kRaw);
  EXPECT_NE(path(*raw_fed, seq, kReadout).back().x, reference.back().x);
}

TEST(LearnedResidual, NeedsTheFrameCamera) {
  const training::TrainSequence seq = sequence();
  auto residual = predictor(model::FlowInputKind::kResidual);
  const std::vector<float> flow(4 * 16 * 16, 0.01f);
  EXPECT_THROW(residual->predict(seq.real, seq.frame_times[15], flow), std::logic_error);
  // Without a flow there is nothing to subtract from: no camera needed.
  auto no_flow = predictor(model::FlowInputKind::kResidual);
  EXPECT_NO_THROW(no_flow->predict(seq.real, seq.frame_times[15], {}));
}

}  // namespace
}  // namespace dvs::core::online
