#include "dvs/core/training/trainer.hpp"

#include <gtest/gtest.h>

#include "dvs/core/training/gyro_corruption.hpp"
#include "dvs/core/training/synthetic.hpp"
#include "tiny_training.hpp"

namespace dvs::core::training {
namespace {

using tiny::batch_of;

TEST(ClipStarts, RespectTheHistoryWindowAndFlows) {
  const std::vector<TrainSequence> data = tiny::data(true);
  const HistoryParams hp;
  const auto starts = clip_starts(data, 10, hp, true);
  ASSERT_FALSE(starts.empty());
  for (const ClipRef& c : starts) {
    const TrainSequence& s = data[static_cast<std::size_t>(c.sequence)];
    EXPECT_GE(s.frame_times[static_cast<std::size_t>(c.start) - 1] - 11 * hp.step_ns,
              s.real.front_time());
    EXPECT_LE(s.frame_times[static_cast<std::size_t>(c.start) + 9] + 10 * hp.step_ns,
              s.real.back_time());
  }
  EXPECT_TRUE(clip_starts(data, 1000, hp, false).empty());
}

// The CI smoke test: a tiny network trained for a few updates; the loss must go down.
void expect_loss_goes_down(bool use_flow, int stage) {
  const std::vector<TrainSequence> data = tiny::data(use_flow || stage == 3);
  Trainer trainer(tiny::config(), tiny::options(use_flow, 2), &data);
  const auto starts = clip_starts(data, 10, HistoryParams{}, stage == 3);
  const std::vector<ClipRef> probe = batch_of(starts, 4, 999);
  const double before = trainer.evaluate(probe, stage, 0).total;
  for (std::uint64_t u = 0; u < 25; ++u) {
    const UpdateStats s = trainer.update(batch_of(starts, 4, u), stage, u);
    ASSERT_TRUE(std::isfinite(s.total));
    ASSERT_GT(s.grad_norm, 0.0);
  }
  const double after = trainer.evaluate(probe, stage, 0).total;
  EXPECT_LT(after, 0.8 * before) << "stage " << stage << " flow " << use_flow;
}

TEST(TrainerSmoke, Stage1SensorOnlyLossGoesDown) {
  expect_loss_goes_down(false, 1);
}
TEST(TrainerSmoke, Stage3WithFlowLossGoesDown) {
  expect_loss_goes_down(true, 3);
}

TEST(Trainer, DeterministicFromTheSeedAndTheThreadSplitOnlyRoundsDifferently) {
  const std::vector<TrainSequence> data = tiny::data(false);
  const auto starts = clip_starts(data, 10, HistoryParams{}, false);
  auto run = [&](int threads) {
    Trainer t(tiny::config(), tiny::options(false, threads), &data);
    double last = 0.0;
    for (std::uint64_t u = 0; u < 3; ++u) {
      last = t.update(batch_of(starts, 4, u), 2, u).total;
    }
    return std::make_pair(last, t.evaluate(batch_of(starts, 4, 5), 2, 0).total);
  };
  const auto a = run(2), b = run(2), c = run(1);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  EXPECT_NEAR(a.second, c.second, 1e-4 * std::abs(a.second) + 1e-9);
}

// The centring weight adds the centring loss in stages 2 and 3 only, so the stage-2 total grows
// by exactly weight × centring and stage 1 is unchanged.
TEST(Trainer, CentringWeightAddsItsTermInStage2Only) {
  const std::vector<TrainSequence> data = tiny::data(false);
  const auto starts = clip_starts(data, 10, HistoryParams{}, false);
  const std::vector<ClipRef> probe = batch_of(starts, 4, 3);
  TrainerOptions plain = tiny::options(false, 1);
  TrainerOptions late = plain;
  late.centring_weight = 3.0;
  Trainer a(tiny::config(), plain, &data);
  Trainer b(tiny::config(), late, &data);
  const UpdateStats s2a = a.evaluate(probe, 2, 0);
  const UpdateStats s2b = b.evaluate(probe, 2, 0);
  EXPECT_EQ(s2a.terms[losses::kCentring], 0.0);
  ASSERT_GT(s2b.terms[losses::kCentring], 0.0);
  EXPECT_NEAR(s2b.total - s2a.total, 3.0 * s2b.terms[losses::kCentring],
              1e-9 + 1e-6 * std::abs(s2b.total));
  EXPECT_EQ(a.evaluate(probe, 1, 0).total, b.evaluate(probe, 1, 0).total);
}

TEST(Trainer, FlowWeightScalesTheStage3FlowTerm) {
  const std::vector<TrainSequence> data = tiny::data(true);
  const auto starts = clip_starts(data, 10, HistoryParams{}, true);
  const std::vector<ClipRef> probe = batch_of(starts, 4, 2);
  TrainerOptions ref = tiny::options(true, 1);
  TrainerOptions heavy = ref;
  heavy.flow_weight = 2.5;
  Trainer a(tiny::config(), ref, &data);
  Trainer b(tiny::config(), heavy, &data);
  const UpdateStats sa = a.evaluate(probe, 3, 0);
  const UpdateStats sb = b.evaluate(probe, 3, 0);
  ASSERT_GT(sa.terms[losses::kFlow], 0.0);
  EXPECT_EQ(sa.terms[losses::kFlow], sb.terms[losses::kFlow]);
  EXPECT_NEAR(sb.total - sa.total, (2.5 - 0.1) * sa.terms[losses::kFlow],
              1e-9 + 1e-6 * std::abs(sb.total));
  EXPECT_EQ(a.evaluate(probe, 2, 0).total, b.evaluate(probe, 2, 0).total);
}

// The smoothness weights reach every stage's objective, and a wider protrusion band (the
// margin a zoom-1.15 crop allows instead of the reference's 4 %) can only lower that term.
TEST(Trainer, SmoothnessWeightsAndProtrusionBandReachTheObjective) {
  const std::vector<TrainSequence> data = tiny::data(false);
  const auto starts = clip_starts(data, 10, HistoryParams{}, false);
  const std::vector<ClipRef> probe = batch_of(starts, 4, 3);
  TrainerOptions ref = tiny::options(false, 1);
  TrainerOptions smooth = ref;
  smooth.c1_weight = 25.0;
  smooth.c2_weight = 1000.0;
  Trainer a(tiny::config(), ref, &data);
  Trainer b(tiny::config(), smooth, &data);
  for (int stage : {1, 2}) {
    const UpdateStats sa = a.evaluate(probe, stage, 0);
    const UpdateStats sb = b.evaluate(probe, stage, 0);
    ASSERT_GT(sa.terms[losses::kC2], 0.0);
    EXPECT_EQ(sa.terms[losses::kC1], sb.terms[losses::kC1]);
    EXPECT_NEAR(sb.total - sa.total, 15.0 * sa.terms[losses::kC1] + 800.0 * sa.terms[losses::kC2],
                1e-9 + 1e-6 * std::abs(sb.total));
  }
  TrainerOptions wide = ref;
  wide.perturb_deg = 20.0;  // start far enough off that the reference band is crossed
  TrainerOptions wider = wide;
  wider.protrusion.inset = 0.0652;
  wider.protrusion.margin = 0.0;
  Trainer c(tiny::config(), wide, &data);
  Trainer d(tiny::config(), wider, &data);
  const double p_ref = c.evaluate(probe, 2, 0).terms[losses::kProtrusion];
  const double p_wide = d.evaluate(probe, 2, 0).terms[losses::kProtrusion];
  ASSERT_GT(p_ref, 0.0);
  EXPECT_LT(p_wide, p_ref);
}

// Gradient clipping: the Adam step sees the gradient scaled to the asked global norm; the stats
// report the norm before clipping.
TEST(Trainer, ClipGradNormScalesTheGlobalGradient) {
  const std::vector<TrainSequence> data = tiny::data(false);
  const auto starts = clip_starts(data, 10, HistoryParams{}, false);
  const auto global_norm = [](engine::nn::Network& net) {
    double s = 0.0;
    for (const engine::Parameter* p : net.parameters()) {
      for (std::int64_t i = 0; i < p->grad().numel(); ++i) {
        s += double(p->grad()[i]) * p->grad()[i];
      }
    }
    return std::sqrt(s);
  };
  TrainerOptions free_opts = tiny::options(false, 1);
  Trainer free_run(tiny::config(), free_opts, &data);
  const UpdateStats a = free_run.update(batch_of(starts, 4, 0), 1, 0);
  ASSERT_GT(a.grad_norm, 0.0);
  EXPECT_NEAR(global_norm(free_run.network()), a.grad_norm, 1e-4 * a.grad_norm);
  TrainerOptions clipped_opts = free_opts;
  clipped_opts.clip_grad_norm = a.grad_norm / 10.0;
  Trainer clipped(tiny::config(), clipped_opts, &data);
  const UpdateStats b = clipped.update(batch_of(starts, 4, 0), 1, 0);
  EXPECT_EQ(b.grad_norm, a.grad_norm);  // reported before clipping
  EXPECT_NEAR(global_norm(clipped.network()), a.grad_norm / 10.0, 1e-4 * a.grad_norm);
  // A bound above the norm changes nothing.
  TrainerOptions loose = free_opts;
  loose.clip_grad_norm = a.grad_norm * 2.0;
  Trainer l(tiny::config(), loose, &data);
  l.update(batch_of(starts, 4, 0), 1, 0);
  EXPECT_EQ(global_norm(l.network()), global_norm(free_run.network()));
}

// Gyro corruption off by default, bit for bit: no measured track, or one that no clip is drawn
// onto, leaves every loss and weight as it was.
TEST(Trainer, GyroCorruptionOffChangesNothing) {
  std::vector<TrainSequence> data = tiny::data(true);
  const auto starts = clip_starts(data, 10, HistoryParams{}, true);
  auto run = [&](const std::vector<TrainSequence>& d, double probability) {
    TrainerOptions o = tiny::options(true, 1);
    o.measured_probability = probability;
    Trainer t(tiny::config(), o, &d);
    std::vector<double> totals;
    for (std::uint64_t u = 0; u < 3; ++u) {
      totals.push_back(t.update(batch_of(starts, 4, u), 3, u).total);
    }
    totals.push_back(t.evaluate(batch_of(starts, 4, 9), 3, 0).total);
    std::vector<float> w;
    for (const engine::Parameter* p : t.network().parameters()) {
      w.insert(w.end(), p->value.data(), p->value.data() + p->value.numel());
    }
    return std::make_pair(totals, w);
  };
  const auto ref = run(data, 1.0);
  EXPECT_EQ(run(data, 0.3), ref);  // no sequence has a measured track: the probability is unused
  std::vector<TrainSequence> with = data;
  for (std::size_t i = 0; i < with.size(); ++i) {
    with[i].measured = corrupted_track(with[i].real, parse_gyro_corruption("offset=30,noise=1"), i);
  }
  EXPECT_EQ(run(with, 0.0), ref);  // a measured track no clip is drawn onto
  const auto on = run(with, 1.0);
  EXPECT_NE(on.first, ref.first);  // and one every clip is: the losses see it
  for (const double v : on.first) {
    EXPECT_TRUE(std::isfinite(v));
  }
}

// `data` with each sequence's measured track set to its true one (an exact gyro run through the
// corrupted branch).
std::vector<TrainSequence> with_exact_measured(std::vector<TrainSequence> data) {
  for (auto& s : data) {
    s.measured = s.real;
  }
  return data;
}

// The same update from the exact and the corrupted branch: total, gradient norm and every term
// agree to rounding.
void expect_same_update(const UpdateStats& sa, const UpdateStats& sb, int stage) {
  EXPECT_NEAR(sa.total, sb.total, 1e-5 * std::abs(sa.total) + 1e-9) << "stage " << stage;
  EXPECT_NEAR(sa.grad_norm, sb.grad_norm, 1e-3 * sa.grad_norm) << "stage " << stage;
  for (int t = 0; t < losses::kLossTerms; ++t) {
    EXPECT_NEAR(sa.terms[t], sb.terms[t], 1e-4 * std::abs(sa.terms[t]) + 1e-9)
        << "stage " << stage << " " << losses::loss_name(t);
  }
}

// With a measured track equal to the truth, the corrupted branch (effective camera
// E = V ⊗ M* ⊗ T, losses on Δq ⊗ G) must give the exact branch's losses and gradients (G =
// identity), to rounding.
TEST(Trainer, GyroCorruptionWithAnExactGyroMatchesTheExactBranch) {
  std::vector<TrainSequence> data = tiny::data(true);
  const auto starts = clip_starts(data, 10, HistoryParams{}, true);
  const std::vector<TrainSequence> same = with_exact_measured(data);
  for (int stage : {1, 2, 3}) {
    TrainerOptions o = tiny::options(true, 1);
    o.centring_weight = 5.0;
    Trainer a(tiny::config(), o, &data), b(tiny::config(), o, &same);
    for (std::uint64_t u = 0; u < 3; ++u) {
      const UpdateStats sa = a.update(batch_of(starts, 4, u), stage, u);
      const UpdateStats sb = b.update(batch_of(starts, 4, u), stage, u);
      expect_same_update(sa, sb, stage);
    }
  }
}

// A Gaussian base changes what the losses judge (V = Δq ⊗ B), and its two forms agree: the exact
// branch's effective step G = B ⊗ V(T − Δ)* and the corrupted branch's B ⊗ M* ⊗ T ⊗ E(T − Δ)*
// with M = T must give the same losses and gradients, to rounding, in every stage.
TEST(Trainer, GaussianBaseIsTheSameInTheExactAndCorruptedBranches) {
  std::vector<TrainSequence> data = tiny::data(true);
  const auto starts = clip_starts(data, 10, HistoryParams{}, true);
  const std::vector<TrainSequence> same = with_exact_measured(data);
  for (int stage : {1, 2, 3}) {
    TrainerOptions o = tiny::options(true, 1);
    o.centring_weight = 5.0;
    TrainerOptions ob = o;
    ob.model.base = model::ModelOptions::GaussianBase{300'000'000, 600'000'000};
    Trainer plain(tiny::config(), o, &data), a(tiny::config(), ob, &data),
        b(tiny::config(), ob, &same);
    for (std::uint64_t u = 0; u < 3; ++u) {
      const UpdateStats sp = plain.update(batch_of(starts, 4, u), stage, u);
      const UpdateStats sa = a.update(batch_of(starts, 4, u), stage, u);
      const UpdateStats sb = b.update(batch_of(starts, 4, u), stage, u);
      EXPECT_TRUE(std::isfinite(sa.total));
      EXPECT_GT(std::abs(sa.total - sp.total), 1e-6 * std::abs(sp.total)) << "stage " << stage;
      expect_same_update(sa, sb, stage);
    }
  }
}

// The chain rule of the corrupted branch: L(Δq ⊗ G) differentiated through qmul_backward
// against central differences, for a G far from identity.
TEST(Trainer, EffectiveStepGradientMatchesFiniteDifferences) {
  losses::StepPoses p;
  p.past = 10;
  for (int j = -10; j <= 10; ++j) {
    const Quat q = Quat::from_axis_angle(Eigen::Vector3d(0.3, 1.0, 0.2).normalized(), 0.004 * j);
    p.real.push_back({q.x, q.y, q.z, q.w});
  }
  const Quat v1 = Quat::from_axis_angle(Eigen::Vector3d(1, 0, 0), 0.01);
  const Quat v2 = Quat::from_axis_angle(Eigen::Vector3d(1, 0.2, 0), 0.015);
  p.v_prev1 = {v1.x, v1.y, v1.z, v1.w};
  p.v_prev2 = {v2.x, v2.y, v2.z, v2.w};
  const Quat gq = Quat::from_axis_angle(Eigen::Vector3d(0.2, -0.5, 1.0).normalized(), 0.03);
  const losses::Q4 g{gq.x, gq.y, gq.z, gq.w};
  losses::LossWeights w = losses::LossWeights::stage(2);
  w.centring = 50.0;
  const losses::LossCamera cam;
  const Quat dq0 = Quat::from_axis_angle(Eigen::Vector3d(0.1, 1.0, -0.3).normalized(), 0.02);
  const losses::Q4 dq{dq0.x, dq0.y, dq0.z, dq0.w};
  const auto loss = [&](const losses::Q4& d) {
    return losses::step_loss(losses::qmul(d, g), p, cam, w, nullptr);
  };
  const losses::StepLoss sl = loss(dq);
  losses::Q4 g_dq{}, g_g{};
  losses::qmul_backward(dq, g, sl.grad, &g_dq, &g_g);
  for (int c = 0; c < 4; ++c) {
    losses::Q4 hi = dq, lo = dq;
    hi[c] += 1e-6;
    lo[c] -= 1e-6;
    const double numeric = (loss(hi).total - loss(lo).total) / 2e-6;
    EXPECT_NEAR(g_dq[c], numeric, 1e-4 * std::abs(numeric) + 1e-6) << "component " << c;
  }
}

TEST(Trainer, RefusesBadClipsAndStages) {
  const std::vector<TrainSequence> data = tiny::data(false);
  Trainer t(tiny::config(), tiny::options(false, 1), &data);
  const std::vector<ClipRef> bad{{5, 1}};
  EXPECT_THROW(t.update(bad, 1, 0), std::invalid_argument);
  const std::vector<ClipRef> good{{0, 20}};
  EXPECT_THROW(t.update(good, 4, 0), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::core::training

namespace dvs::core::training {
namespace {

TEST(ResumableAdam, SameBitsAsTheEngineAdamAndResumesExactly) {
  engine::nn::Network a(tiny::config()), b(tiny::config()), c(tiny::config());
  a.init(1);
  b.init(1);
  c.init(1);
  engine::optim::AdamOptions o{1e-3f, 0.9f, 0.999f, 1e-8f, 1e-4f, false};
  engine::optim::Adam ea(a.parameters(), o);
  ResumableAdam rb(b.parameters(), o);
  auto fill_grads = [](engine::nn::Network& n, int step) {
    int i = 0;
    for (engine::Parameter* p : n.parameters()) {
      for (std::int64_t j = 0; j < p->grad().numel(); ++j) {
        p->grad()[j] = std::sin(0.37f * static_cast<float>(j + 11 * i + 101 * step));
      }
      ++i;
    }
  };
  for (int s = 0; s < 3; ++s) {
    fill_grads(a, s);
    fill_grads(b, s);
    ea.step();
    rb.step();
  }
  // c resumes from b's weights and moments, then all take two more steps.
  const auto pa = a.parameters(), pb = b.parameters(), pc = c.parameters();
  for (std::size_t i = 0; i < pb.size(); ++i) {
    std::copy(pb[i]->value.data(), pb[i]->value.data() + pb[i]->value.numel(), pc[i]->value.data());
  }
  ResumableAdam rc(c.parameters(), o);
  rc.load_state(rb.state(), "test");
  for (int s = 3; s < 5; ++s) {
    fill_grads(a, s);
    fill_grads(b, s);
    fill_grads(c, s);
    ea.step();
    rb.step();
    rc.step();
  }
  for (std::size_t i = 0; i < pa.size(); ++i) {
    for (std::int64_t j = 0; j < pa[i]->value.numel(); ++j) {
      ASSERT_EQ(pa[i]->value[j], pb[i]->value[j]) << pa[i]->name;
      ASSERT_EQ(pb[i]->value[j], pc[i]->value[j]) << pb[i]->name;
    }
  }
  engine::io::WeightFile bad = rb.state();
  bad.tensors.pop_back();
  EXPECT_THROW(rc.load_state(bad, "bad"), engine::io::WeightFileError);
}

}  // namespace
}  // namespace dvs::core::training
