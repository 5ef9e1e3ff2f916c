// The trainer's residual flow input (model.flow_input=residual): the network sees the flow minus
// the rotation flow of the track its clip is rolled out on (the measured one when corrupted).
#include <gtest/gtest.h>

#include "dvs/core/model/rotation_flow.hpp"
#include "dvs/core/training/gyro_corruption.hpp"
#include "dvs/core/training/synthetic.hpp"
#include "dvs/core/training/trainer.hpp"
#include "tiny_training.hpp"

namespace dvs::core::training {
namespace {

// The tiny data's two sequences with a corrupted measured track and a 20 ms readout; every flow
// is `fill(sequence, frame)`.
template <typename Fill>
std::vector<TrainSequence> data_with(Fill fill) {
  std::vector<TrainSequence> data = tiny::data(true);
  for (std::size_t i = 0; i < data.size(); ++i) {
    TrainSequence& seq = data[i];
    seq.readout_ns = 20'000'000;
    seq.measured = corrupted_track(seq.real, parse_gyro_corruption("offset=30,noise=1"), i + 1);
    for (std::size_t k = 1; k < seq.flows.size(); ++k) {
      if (seq.has_flow(k)) {
        fill(seq, k);
      }
    }
  }
  return data;
}

void rotation_of(const TrainSequence& seq, const OrientationTrack& track, std::size_t k,
                 std::vector<float>& out) {
  model::rotation_flow(
      track, {seq.frame_times[k - 1], seq.frame_times[k], seq.readout_ns, seq.camera.intrinsics()},
      seq.flow_w, seq.flow_h, out);
}

// Totals and weights after a few stage-2 updates (no flow loss: only the network's input differs).
std::pair<std::vector<double>, std::vector<float>> run(const std::vector<TrainSequence>& data,
                                                       model::FlowInputKind input) {
  TrainerOptions o = tiny::options(true, 1);
  o.model.flow_input = input;
  o.measured_probability = 1.0;
  Trainer t(tiny::config(), o, &data);
  const auto starts = clip_starts(data, 10, HistoryParams{}, true);
  std::vector<double> totals;
  for (std::uint64_t u = 0; u < 3; ++u) {
    totals.push_back(t.update(tiny::batch_of(starts, 4, u), 2, u).total);
  }
  std::vector<float> w;
  for (const engine::Parameter* p : t.network().parameters()) {
    w.insert(w.end(), p->value.data(), p->value.data() + p->value.numel());
  }
  return {totals, w};
}

TEST(ResidualFlowTraining, TheNetworkSeesTheFlowLessTheMeasuredRotation) {
  // Flows that are exactly the measured track's rotation flow: the residual input is zero, the
  // same as a raw model fed zero flows.
  const auto measured_rotation =
      data_with([](TrainSequence& s, std::size_t k) { rotation_of(s, s.measured, k, s.flows[k]); });
  const auto zeros = data_with([](TrainSequence& s, std::size_t k) {
    std::fill(s.flows[k].begin(), s.flows[k].end(), 0.0f);
  });
  const auto reference = run(zeros, model::FlowInputKind::kRaw);
  EXPECT_EQ(run(measured_rotation, model::FlowInputKind::kResidual), reference);
  // The true track's rotation flow is not what the corrupted clips' network may subtract.
  const auto true_rotation =
      data_with([](TrainSequence& s, std::size_t k) { rotation_of(s, s.real, k, s.flows[k]); });
  EXPECT_NE(run(true_rotation, model::FlowInputKind::kResidual).first, reference.first);
  // And the raw model does see those flows.
  EXPECT_NE(run(measured_rotation, model::FlowInputKind::kRaw).first, reference.first);
}

}  // namespace
}  // namespace dvs::core::training
