// The tape over a whole (small) network unrolled over several steps: finite differences of every
// parameter kind, SIMD backend against reference backend, determinism, and a long sequence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dvs/engine/autodiff/tape.hpp"
#include "dvs/engine/nn/network.hpp"
#include "grad_check.hpp"
#include "test_util.hpp"

namespace dvs::engine::nn {
namespace {

using testing::TestRng;

NetworkConfig small_config() {
  NetworkConfig c;
  c.in_channels = 2;
  c.in_h = 9;  // floor mode on the way down: 9x10 -> 4x5 -> 2x2
  c.in_w = 10;
  c.conv_channels = {3, 4, 5};
  c.pool = 2;
  c.code = 6;
  c.pose_features = 5;
  c.lstm_hidden = {7, 6};
  c.fc_hidden = 8;
  return c;
}

struct Clip {
  int n, steps;
  std::vector<std::vector<float>> flow, poses, weights;  // per step
};

Clip make_clip(const NetworkConfig& c, int n, int steps, std::uint64_t seed) {
  TestRng rng(seed);
  Clip clip{n, steps, {}, {}, {}};
  for (int t = 0; t < steps; ++t) {
    clip.flow.push_back(rng.vec(std::size_t(n) * c.in_channels * c.in_h * c.in_w));
    clip.poses.push_back(rng.vec(std::size_t(n) * c.pose_features));
    clip.weights.push_back(rng.vec(std::size_t(n) * 4));
  }
  return clip;
}

// Runs the clip; loss = sum_t <weights_t, q_t>. With `backward`, leaves gradients in the
// network's parameters (zeroed first unless `zero_first` is false: then they add up).
double run_clip(Network& net, Tape& tape, const Clip& clip, bool backward, bool zero_first = true) {
  const NetworkConfig& c = net.config();
  tape.clear();
  if (zero_first) {
    net.zero_grad();
  }
  auto state = net.zero_state(tape, clip.n);
  std::vector<Var> outs;
  for (int t = 0; t < clip.steps; ++t) {
    const Var flow =
        tape.constant(clip.flow[t].data(), Shape::nchw(clip.n, c.in_channels, c.in_h, c.in_w));
    const Var poses = tape.constant(clip.poses[t].data(), Shape::nc(clip.n, c.pose_features));
    outs.push_back(net.step(tape, flow, poses, state));
  }
  double loss = 0.0;
  for (int t = 0; t < clip.steps; ++t) {
    const float* q = tape.data(outs[t]);
    for (int i = 0; i < clip.n * 4; ++i) {
      loss += double(q[i]) * clip.weights[t][i];
    }
  }
  if (backward) {
    for (int t = 0; t < clip.steps; ++t) {
      std::memcpy(tape.grad(outs[t]), clip.weights[t].data(), clip.weights[t].size() * 4);
    }
    tape.backward();
  }
  return loss;
}

// Every parameter's gradient, copied, in parameters() order.
std::vector<std::vector<float>> gradient_copies(Network& net) {
  std::vector<std::vector<float>> out;
  for (Parameter* p : net.parameters()) {
    out.emplace_back(p->grad().data(), p->grad().data() + p->grad().numel());
  }
  return out;
}

// Step and tolerance per tensor. Away from the encoder a large step keeps the float rounding of
// the loss small against the gradient (relative errors reached: <= 5e-3, the ReLU of fc1 the
// largest). A step in an encoder conv moves many ReLU and max-pool kinks downstream, so those
// take a smaller step, whose rounding noise is ~1e-2 of their small (~5e-3) gradients. Both
// tolerances stay far below the error of a zero (1), sign-flipped (2) or 10 % mis-scaled (0.1)
// gradient.
struct GradCheck {
  float eps;
  double tol;
};
GradCheck grad_check_for(const Parameter& p) {
  if (p.name.rfind("encoder.conv", 0) == 0) {
    return {3e-3f, 5e-2};
  }
  return {1e-2f, 2e-2};
}

TEST(Network, ReferenceShapesOfDesign) {
  const NetworkConfig c;
  EXPECT_EQ(c.stage_h(1), 67);
  EXPECT_EQ(c.stage_w(1), 120);
  EXPECT_EQ(c.stage_h(4), 1);
  EXPECT_EQ(c.stage_w(4), 1);
  EXPECT_EQ(c.encoder_features(), 128);
  EXPECT_EQ(NetworkConfig::from_map(c.to_map()).to_map(), c.to_map());
  auto bad = c.to_map();
  bad["pool"] = "four";
  EXPECT_THROW(NetworkConfig::from_map(bad), std::invalid_argument);
  bad.erase("pool");
  EXPECT_THROW(NetworkConfig::from_map(bad), std::invalid_argument);
}

TEST(Network, WholeNetworkGradientMatchesFiniteDifferencesOverUnrolledSteps) {
  Network net(small_config());
  net.init(5);
  const Clip clip = make_clip(net.config(), 2, 3, 99);
  Tape tape(true, Backend{simd::best_level(), true});
  run_clip(net, tape, clip, true);
  const std::vector<std::vector<float>> analytic = gradient_copies(net);
  Tape probe(false, Backend{simd::best_level(), true});
  auto loss = [&] { return run_clip(net, probe, clip, false); };
  // Every parameter tensor on its own scale (see expect_gradient_scaled): a zero, sign-flipped or
  // mis-scaled gradient of any one tensor fails (grad_check_for: the step and tolerance).
  std::size_t i = 0;
  double worst = 0.0;
  for (Parameter* p : net.parameters()) {
    // Bump the version so the packed LSTM weights follow each perturbation.
    float* data = p->value.data();
    const std::size_t n = static_cast<std::size_t>(p->value.numel());
    const std::size_t stride = n > 60 ? n / 30 : 1;
    auto versioned_loss = [&] {
      ++p->version;
      return loss();
    };
    const GradCheck g = grad_check_for(*p);
    const double rel = testing::expect_gradient_scaled(p->name, data, n, analytic[i++],
                                                       versioned_loss, g.eps, g.tol, stride);
    std::printf("  %-22s relative error %.2e\n", p->name.c_str(), rel);
    worst = std::max(worst, rel);
  }
  std::printf("  worst over all tensors: %.2e\n", worst);
}

// The same check through the optimized kernels (the SIMD backend training uses), at every level.
TEST(Network, WholeNetworkSimdGradientMatchesFiniteDifferences) {
  Network net(small_config());
  net.init(5);
  const Clip clip = make_clip(net.config(), 2, 3, 99);
  for (simd::Level level : testing::runnable_levels()) {
    Tape tape(true, Backend{level, false});
    run_clip(net, tape, clip, true);
    const std::vector<std::vector<float>> analytic = gradient_copies(net);
    Tape probe(false, Backend{level, false});
    std::size_t i = 0;
    for (Parameter* p : net.parameters()) {
      const std::size_t n = static_cast<std::size_t>(p->value.numel());
      auto versioned_loss = [&] {
        ++p->version;
        return run_clip(net, probe, clip, false);
      };
      const GradCheck g = grad_check_for(*p);
      testing::expect_gradient_scaled(std::string(simd::level_name(level)) + " " + p->name,
                                      p->value.data(), n, analytic[i++], versioned_loss, g.eps,
                                      g.tol, n > 60 ? n / 15 : 1);
    }
  }
}

TEST(Network, SimdBackendMatchesReferenceBackend) {
  Network net(small_config());
  net.init(6);
  const Clip clip = make_clip(net.config(), 3, 4, 7);
  Tape ref_tape(true, Backend{simd::best_level(), true});
  const double ref_loss = run_clip(net, ref_tape, clip, true);
  const std::vector<std::vector<float>> ref_grads = gradient_copies(net);
  for (simd::Level level : testing::runnable_levels()) {
    Tape tape(true, Backend{level, false});
    EXPECT_NEAR(run_clip(net, tape, clip, true), ref_loss, 1e-4) << simd::level_name(level);
    std::size_t i = 0;
    for (Parameter* p : net.parameters()) {
      for (std::int64_t k = 0; k < p->grad().numel(); ++k) {
        ASSERT_NEAR(p->grad()[k], ref_grads[i][k], 1e-4 * (1 + std::abs(ref_grads[i][k])))
            << simd::level_name(level) << " " << p->name << " " << k;
      }
      ++i;
    }
  }
}

// A batch goes through the conv stages one sample at a time (views of the flow's rows, then the
// features stacked): each sample's code must be the one it gets alone.
TEST(Network, BatchEncodesEverySampleAsAlone) {
  Network net(small_config());
  net.init(4);
  const NetworkConfig& c = net.config();
  const int n = 3;
  const std::size_t sample = std::size_t(c.in_channels) * c.in_h * c.in_w;
  TestRng rng(12);
  const std::vector<float> flow = rng.vec(n * sample);
  for (simd::Level level : testing::runnable_levels()) {
    Tape tape(true, Backend{level, false});
    const Var batch =
        net.encode(tape, tape.constant(flow.data(), Shape::nchw(n, c.in_channels, c.in_h, c.in_w)));
    ASSERT_EQ(tape.shape(batch).to_string(), Shape::nc(n, c.code).to_string());
    for (int i = 0; i < n; ++i) {
      const Var alone = net.encode(
          tape,
          tape.constant(flow.data() + i * sample, Shape::nchw(1, c.in_channels, c.in_h, c.in_w)));
      for (int j = 0; j < c.code; ++j) {
        EXPECT_NEAR(tape.data(batch)[i * c.code + j], tape.data(alone)[j], 1e-6)
            << simd::level_name(level) << " sample " << i << " feature " << j;
      }
    }
  }
}

// zero_grad() only marks the gradients zero; the LSTM's weight-gradient product then stores
// instead of adding. Without it, a second backward must add to the first (every parameter
// twice its single-run gradient), and after it the gradients must be the single run's again.
TEST(Network, GradientsAccumulateUntilZeroed) {
  Network net(small_config());
  net.init(8);
  const Clip clip = make_clip(net.config(), 2, 3, 5);
  for (simd::Level level : testing::runnable_levels()) {
    Tape tape(true, Backend{level, false});
    run_clip(net, tape, clip, true);
    const std::vector<std::vector<float>> once = gradient_copies(net);
    run_clip(net, tape, clip, true, /*zero_first=*/false);
    std::size_t i = 0;
    for (Parameter* p : net.parameters()) {
      for (std::int64_t k = 0; k < p->grad().numel(); ++k) {
        ASSERT_NEAR(p->grad()[k], 2.0f * once[i][k], 1e-6 * (1 + std::abs(once[i][k])))
            << simd::level_name(level) << " " << p->name << " " << k;
      }
      ++i;
    }
    run_clip(net, tape, clip, true);
    i = 0;
    for (Parameter* p : net.parameters()) {
      for (std::int64_t k = 0; k < p->grad().numel(); ++k) {
        ASSERT_EQ(p->grad()[k], once[i][k])
            << simd::level_name(level) << " " << p->name << " " << k;
      }
      ++i;
    }
  }
}

TEST(Network, SameSeedSingleThreadIsBitIdentical) {
  std::vector<float> first;
  for (int run = 0; run < 2; ++run) {
    Network net(small_config());
    net.init(1234);
    const Clip clip = make_clip(net.config(), 2, 3, 55);
    Tape tape;
    const double loss = run_clip(net, tape, clip, true);
    std::vector<float> all{static_cast<float>(loss)};
    for (Parameter* p : net.parameters()) {
      all.insert(all.end(), p->value.data(), p->value.data() + p->value.numel());
      all.insert(all.end(), p->grad().data(), p->grad().data() + p->grad().numel());
    }
    if (run == 0) {
      first = all;
    } else {
      ASSERT_EQ(all.size(), first.size());
      EXPECT_EQ(std::memcmp(all.data(), first.data(), all.size() * sizeof(float)), 0);
    }
  }
}

// Training's workers: each thread has its own copy of the network and its own tape. Run at
// once on two threads, each part gives bit-for-bit the loss and gradients it gives alone, so an
// update at a fixed thread count is deterministic (nothing is shared between tapes or networks).
TEST(Network, WorkerThreadsOnTheirOwnNetworksAreBitIdenticalToSequentialRuns) {
  const NetworkConfig c = small_config();
  const std::vector<Clip> clips = {make_clip(c, 2, 3, 61), make_clip(c, 3, 3, 62)};
  auto gradients = [](Network& net, double loss) {
    std::vector<float> all{static_cast<float>(loss)};
    for (Parameter* p : net.parameters()) {
      all.insert(all.end(), p->grad().data(), p->grad().data() + p->grad().numel());
    }
    return all;
  };
  std::vector<std::vector<float>> alone(clips.size()), together(clips.size());
  for (std::size_t i = 0; i < clips.size(); ++i) {
    Network net(c);
    net.init(77);
    Tape tape;
    alone[i] = gradients(net, run_clip(net, tape, clips[i], true));
  }
  std::vector<std::unique_ptr<Network>> nets;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    nets.push_back(std::make_unique<Network>(c));
    nets.back()->init(77);
  }
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    threads.emplace_back([&, i] {
      Tape tape;
      together[i] = gradients(*nets[i], run_clip(*nets[i], tape, clips[i], true));
    });
  }
  for (auto& t : threads) {
    t.join();
  }
  for (std::size_t i = 0; i < clips.size(); ++i) {
    ASSERT_EQ(together[i].size(), alone[i].size());
    EXPECT_EQ(std::memcmp(together[i].data(), alone[i].data(), alone[i].size() * sizeof(float)), 0)
        << "worker " << i;
  }
}

TEST(Network, LongSequenceBackwardHasNoDepthLimit) {
  NetworkConfig c = small_config();
  Network net(c);
  net.init(3);
  const int steps = testing::light_mode() ? 60 : 400;
  const Clip clip = make_clip(c, 1, steps, 8);
  Tape tape;
  run_clip(net, tape, clip, true);
  EXPECT_GE(tape.node_count(), std::size_t(steps) * 10);
  double norm = 0.0;
  for (Parameter* p : net.parameters()) {
    for (std::int64_t k = 0; k < p->grad().numel(); ++k) {
      norm += double(p->grad()[k]) * p->grad()[k];
    }
  }
  EXPECT_TRUE(std::isfinite(norm));
  EXPECT_GT(norm, 0.0);
}

TEST(Network, OutputIsAUnitQuaternion) {
  Network net(small_config());
  net.init(9);
  const Clip clip = make_clip(net.config(), 2, 1, 3);
  Tape tape(false);
  auto state = net.zero_state(tape, 2);
  const NetworkConfig& c = net.config();
  const Var q = net.step(tape, tape.constant(clip.flow[0].data(), Shape::nchw(2, 2, 9, 10)),
                         tape.constant(clip.poses[0].data(), Shape::nc(2, c.pose_features)), state);
  for (int r = 0; r < 2; ++r) {
    const float* v = tape.data(q) + 4 * r;
    EXPECT_NEAR(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3], 1.0, 1e-5);
  }
  EXPECT_EQ(tape.node_count(), 0u);  // not recording: nothing kept for backward
}

}  // namespace
}  // namespace dvs::engine::nn
