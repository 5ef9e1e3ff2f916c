#include "dvs/core/losses/losses.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "dvs/core/quaternion.hpp"

namespace dvs::core::losses {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Q4 to_q4(const Quat& q) {
  const Quat c = canonical(q);
  return {c.x, c.y, c.z, c.w};
}

Q4 random_rotation(std::mt19937_64& rng, double max_deg) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, max_deg * kDeg);
  return to_q4(Quat::from_axis_angle(Eigen::Vector3d(n(rng), n(rng), n(rng)), u(rng)));
}

StepPoses random_poses(std::mt19937_64& rng, double max_deg) {
  StepPoses p;
  p.past = 10;
  for (int j = -10; j <= 10; ++j) {
    p.real.push_back(random_rotation(rng, max_deg));
  }
  p.v_prev1 = random_rotation(rng, max_deg);
  p.v_prev2 = random_rotation(rng, max_deg);
  return p;
}

// Central differences in double against the hand-written gradient.
void expect_gradient(const std::function<double(const Q4&, Q4*)>& loss, const Q4& at,
                     const char* what) {
  Q4 g{};
  loss(at, &g);
  const double h = 1e-6;
  double scale = 1e-8;
  for (double v : g) {
    scale = std::max(scale, std::abs(v));
  }
  for (int i = 0; i < 4; ++i) {
    Q4 a = at, b = at;
    a[i] += h;
    b[i] -= h;
    const double fd = (loss(a, nullptr) - loss(b, nullptr)) / (2 * h);
    EXPECT_NEAR(g[i], fd, 1e-6 * scale + 1e-9) << what << " component " << i;
  }
}

TEST(Quat4, MatchesCoreQuaternion) {
  std::mt19937_64 rng(1);
  for (int t = 0; t < 20; ++t) {
    const Q4 a = random_rotation(rng, 90), b = random_rotation(rng, 90);
    const Quat qa{a[0], a[1], a[2], a[3]}, qb{b[0], b[1], b[2], b[3]};
    const Quat c = qa * qb;
    const Q4 d = qmul(a, b);
    EXPECT_NEAR(d[0], c.x, 1e-14);
    EXPECT_NEAR(d[1], c.y, 1e-14);
    EXPECT_NEAR(d[2], c.z, 1e-14);
    EXPECT_NEAR(d[3], c.w, 1e-14);
    const Eigen::Matrix3d R = to_rotation_matrix(qa);
    const M3 r = rotation(a);
    for (int i = 0; i < 9; ++i) {
      EXPECT_NEAR(r[static_cast<std::size_t>(i)], R(i / 3, i % 3), 1e-14);
    }
  }
}

TEST(Quat4, ProductAndRotationGradients) {
  std::mt19937_64 rng(2);
  const Q4 b = random_rotation(rng, 40), w = random_rotation(rng, 40);
  const M3 wm = rotation(w);
  // L = <w, a⊗b> + <W, R(a⊗b)> exercises both backward functions.
  auto loss = [&](const Q4& a, Q4* g) {
    const Q4 c = qmul(a, b);
    const M3 r = rotation(c);
    double l = qdot(w, c);
    for (int i = 0; i < 9; ++i) {
      l += wm[static_cast<std::size_t>(i)] * r[static_cast<std::size_t>(i)];
    }
    if (g != nullptr) {
      Q4 gc = w;
      rotation_backward(c, wm, &gc);
      *g = Q4{};
      qmul_backward(a, b, gc, g, nullptr);
    }
    return l;
  };
  expect_gradient(loss, random_rotation(rng, 40), "product+rotation (left)");
  auto loss_right = [&](const Q4& a, Q4* g) {
    const Q4 c = qmul(b, a);
    if (g != nullptr) {
      *g = Q4{};
      qmul_backward(b, a, w, nullptr, g);
    }
    return qdot(w, c);
  };
  expect_gradient(loss_right, random_rotation(rng, 40), "product (right)");
}

TEST(Losses, ZeroWhereTheyShouldBe) {
  StepPoses p;
  p.real.assign(21, kIdentity);
  EXPECT_DOUBLE_EQ(follow_loss(kIdentity, p, nullptr), 0.0);
  EXPECT_DOUBLE_EQ(c1_smooth_loss(kIdentity, nullptr), 0.0);
  EXPECT_DOUBLE_EQ(c2_smooth_loss(kIdentity, p, nullptr), 0.0);
  EXPECT_DOUBLE_EQ(protrusion_loss(kIdentity, p, LossCamera{}, nullptr), 0.0);
  EXPECT_LT(angle_loss(kIdentity, p, nullptr), 1e-12);
  // A sign flip of Δq is the same rotation: the same loss.
  const Q4 neg{-0.01, 0.02, -0.03, -0.9993};
  const Q4 pos{0.01, -0.02, 0.03, 0.9993};
  EXPECT_DOUBLE_EQ(c1_smooth_loss(neg, nullptr), c1_smooth_loss(pos, nullptr));
}

// Σ g_j |v − r_j|² = |v − Σ g_j r_j|² + const: the centring loss pulls v toward the weighted
// mean of the real poses, so its gradient is that of the MSE to the mean, and it is blind to
// nothing but that mean (a constant offset shows up, unlike in C1/C2).
TEST(Losses, CentringPullsTowardTheWeightedMeanOfTheRealPoses) {
  std::mt19937_64 rng(11);
  const StepPoses p = random_poses(rng, 3.0);
  const double sigma = 2.5;
  double wsum = 0.0;
  for (int j = -10; j <= 10; ++j) {
    wsum += std::exp(-0.5 * j * j / (sigma * sigma));
  }
  Q4 mean{};
  for (int j = -10; j <= 10; ++j) {
    const double w = std::exp(-0.5 * j * j / (sigma * sigma)) / wsum;
    for (int i = 0; i < 4; ++i) {
      mean[i] += w * p.r(j)[i];
    }
  }
  StepPoses at_mean = p;
  at_mean.real.assign(21, mean);
  for (int t = 0; t < 5; ++t) {
    const Q4 dq = random_rotation(rng, 2.0);
    Q4 g{}, g_mean{};
    centring_loss(dq, p, &g, sigma);
    centring_loss(dq, at_mean, &g_mean, sigma);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(g[i], g_mean[i], 1e-12) << i;
    }
  }
  StepPoses still;
  still.real.assign(21, kIdentity);
  EXPECT_DOUBLE_EQ(centring_loss(kIdentity, still, nullptr), 0.0);
  // A constant 1° offset costs what MSE says: |v − r|² / 4 with |v − r| = 2 sin(0.25°).
  const Q4 offset = to_q4(Quat::from_axis_angle(Eigen::Vector3d::UnitY(), 1.0 * kDeg));
  const double chord = 2.0 * std::sin(0.25 * kDeg);
  EXPECT_NEAR(centring_loss(offset, still, nullptr), chord * chord / 4.0, 1e-12);
  EXPECT_THROW(centring_loss(offset, still, nullptr, 0.0), std::invalid_argument);
}

TEST(Losses, AngleLossSwitchesOnPastSixDegrees) {
  StepPoses p;
  p.real.assign(21, kIdentity);
  const Q4 small = to_q4(Quat::from_axis_angle(Eigen::Vector3d::UnitX(), 3 * kDeg));
  const Q4 large = to_q4(Quat::from_axis_angle(Eigen::Vector3d::UnitX(), 9 * kDeg));
  EXPECT_LT(angle_loss(small, p, nullptr), 1e-3);
  EXPECT_NEAR(angle_loss(large, p, nullptr), 9 * kDeg, 1e-3);
}

TEST(Losses, ProtrusionGrowsWithRotationAndClamps) {
  StepPoses p;
  p.real.assign(21, kIdentity);
  const LossCamera cam;
  auto at = [&](double deg) {
    return protrusion_loss(to_q4(Quat::from_axis_angle(Eigen::Vector3d::UnitY(), deg * kDeg)), p,
                           cam, nullptr);
  };
  // Δq is applied once per step and extrapolated up to 9 times (pose 8).
  EXPECT_DOUBLE_EQ(at(0.05), 0.0);  // within the 4% slack
  EXPECT_GT(at(0.5), 0.0);
  EXPECT_GT(at(1.0), at(0.5));
  // Weights sum to 0.272; each term clamps at 1.
  EXPECT_LE(at(60.0), 0.0723 + 0.0683 + 0.0579 + 0.0438 + 0.0297 + 1e-12);
}

TEST(Losses, FiniteDifferenceGradients) {
  std::mt19937_64 rng(3);
  const LossCamera cam;
  for (int t = 0; t < 25; ++t) {
    const StepPoses p = random_poses(rng, 8.0);
    const Q4 dq = random_rotation(rng, 4.0);
    expect_gradient([&](const Q4& q, Q4* g) { return follow_loss(q, p, g); }, dq, "follow");
    expect_gradient([&](const Q4& q, Q4* g) { return centring_loss(q, p, g); }, dq, "centring");
    expect_gradient([&](const Q4& q, Q4* g) { return centring_loss(q, p, g, 6.0); }, dq,
                    "centring sigma 6");
    expect_gradient([&](const Q4& q, Q4* g) { return angle_loss(q, p, g); }, dq, "angle");
    expect_gradient([&](const Q4& q, Q4* g) { return c1_smooth_loss(q, g); }, dq, "c1");
    expect_gradient([&](const Q4& q, Q4* g) { return c2_smooth_loss(q, p, g); }, dq, "c2");
    expect_gradient([&](const Q4& q, Q4* g) { return protrusion_loss(q, p, cam, g); }, dq,
                    "protrusion");
  }
}

TEST(Losses, ProtrusionGradientIsNonZeroWhenActive) {
  std::mt19937_64 rng(4);
  StepPoses p = random_poses(rng, 1.0);
  const Q4 dq = to_q4(Quat::from_axis_angle(Eigen::Vector3d(0.3, 1.0, 0.1), 5 * kDeg));
  Q4 g{};
  EXPECT_GT(protrusion_loss(dq, p, LossCamera{}, &g), 0.0);
  EXPECT_GT(std::abs(g[0]) + std::abs(g[1]) + std::abs(g[2]), 1e-6);
}

std::vector<float> random_flow(std::mt19937_64& rng, int w, int h, double amp) {
  std::uniform_real_distribution<double> u(-amp, amp);
  std::vector<float> f(static_cast<std::size_t>(4 * w * h));
  for (auto& v : f) {
    v = static_cast<float>(u(rng));
  }
  return f;
}

TEST(Losses, FlowLossZeroForConsistentMotionAndFiniteDifference) {
  std::mt19937_64 rng(5);
  const LossCamera cam{100.0, 100.0, 80.0, 60.0, 160.0, 120.0};
  StepPoses p;
  p.real.assign(21, kIdentity);
  const int w = 16, h = 12;
  std::vector<float> zero(static_cast<std::size_t>(4 * w * h), 0.0f);
  FlowPair pair{zero.data(), w, h, kIdentity, kIdentity};
  EXPECT_DOUBLE_EQ(flow_loss(kIdentity, p, pair, cam, nullptr), 0.0);
  // With a static camera and a stabilizer that rotates the view, a zero flow costs something.
  const Q4 turn = to_q4(Quat::from_axis_angle(Eigen::Vector3d::UnitY(), 2 * kDeg));
  EXPECT_GT(flow_loss(turn, p, pair, cam, nullptr), 1e-4);

  for (int t = 0; t < 10; ++t) {
    StepPoses q = random_poses(rng, 5.0);
    const std::vector<float> flow = random_flow(rng, w, h, 0.1);
    FlowPair fp{flow.data(), w, h, random_rotation(rng, 5.0), random_rotation(rng, 5.0)};
    const Q4 dq = random_rotation(rng, 3.0);
    expect_gradient([&](const Q4& a, Q4* g) { return flow_loss(a, q, fp, cam, g); }, dq, "flow");
  }
}

TEST(Losses, StepLossCombinesTheStageTerms) {
  std::mt19937_64 rng(6);
  const StepPoses p = random_poses(rng, 8.0);
  const Q4 dq = random_rotation(rng, 4.0);
  for (int stage = 1; stage <= 2; ++stage) {
    const LossWeights w = LossWeights::stage(stage);
    expect_gradient(
        [&](const Q4& q, Q4* g) {
          const StepLoss s = step_loss(q, p, LossCamera{}, w, nullptr);
          if (g != nullptr) {
            *g = s.grad;
          }
          return s.total;
        },
        dq, "step loss");
  }
  const StepLoss s1 = step_loss(dq, p, LossCamera{}, LossWeights::stage(1), nullptr);
  EXPECT_NEAR(s1.total,
              10 * s1.terms[kFollow] + s1.terms[kAngle] + 10 * s1.terms[kC1] + 200 * s1.terms[kC2],
              1e-12);
  EXPECT_EQ(s1.terms[kProtrusion], 0.0);
  EXPECT_THROW(LossWeights::stage(4), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::core::losses
