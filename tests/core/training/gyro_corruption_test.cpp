#include "dvs/core/training/gyro_corruption.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/LU>

#include "dvs/core/motion/gyro_integration.hpp"

namespace dvs::core::training {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

// A 200 Hz log of `seconds`, rates (deg/s) from `rate(t)`.
template <class F>
std::vector<GyroSample> log_of(double seconds, F rate) {
  std::vector<GyroSample> g;
  for (int i = 0; i <= static_cast<int>(seconds * 200); ++i) {
    const double t = i / 200.0;
    g.push_back({static_cast<TimeNs>(std::llround(t * 1e9)), rate(t) / kDeg});
  }
  return g;
}

std::vector<GyroSample> still(double seconds) {
  return log_of(seconds, [](double) { return Eigen::Vector3d::Zero().eval(); });
}

TEST(GyroCorruption, ParsesItsSpecAndIsOffByDefault) {
  EXPECT_FALSE(parse_gyro_corruption("").enabled());
  EXPECT_FALSE(parse_gyro_corruption("seed=3").enabled());
  EXPECT_FALSE(parse_gyro_corruption("offset=20,prob=0").enabled());
  const GyroCorruption c =
      parse_gyro_corruption("noise=0.5,bias=1,walk=0.1,offset=20,seed=9,prob=0.7");
  EXPECT_TRUE(c.enabled());
  EXPECT_EQ(c.noise_dps, 0.5);
  EXPECT_EQ(c.bias_dps, 1.0);
  EXPECT_EQ(c.bias_walk_dps, 0.1);
  EXPECT_EQ(c.offset_ms, 20.0);
  EXPECT_EQ(c.seed, 9u);
  EXPECT_EQ(c.probability, 0.7);
  EXPECT_EQ(to_string(parse_gyro_corruption(to_string(c))), to_string(c));
  EXPECT_THROW(parse_gyro_corruption("noise"), std::invalid_argument);
  EXPECT_THROW(parse_gyro_corruption("noise=-1"), std::invalid_argument);
  EXPECT_THROW(parse_gyro_corruption("prob=2"), std::invalid_argument);
  EXPECT_THROW(parse_gyro_corruption("jitter=1"), std::invalid_argument);
}

TEST(GyroCorruption, DeterministicFromSeedAndStream) {
  const auto g = log_of(5.0, [](double t) {
    return Eigen::Vector3d(10 * std::sin(3 * t), 5 * std::cos(7 * t), 2.0);
  });
  const GyroCorruption c = parse_gyro_corruption("noise=0.3,bias=0.5,walk=0.2,offset=15,seed=4");
  const auto a = corrupt_gyro(g, c, 7), b = corrupt_gyro(g, c, 7);
  ASSERT_EQ(a.size(), g.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t_ns, b[i].t_ns);
    EXPECT_EQ(a[i].omega, b[i].omega);
  }
  GyroCorruption other = c;
  other.seed = 5;
  EXPECT_NE(corrupt_gyro(g, other, 7)[10].omega, a[10].omega);
  EXPECT_NE(corrupt_gyro(g, c, 8)[10].omega, a[10].omega);
}

TEST(GyroCorruption, RatesOfATrackIntegrateBackToIt) {
  const auto g = log_of(4.0, [](double t) {
    return Eigen::Vector3d(40 * std::sin(3 * t), -25 * std::cos(5 * t), 10 * t);
  });
  const OrientationTrack truth = OrientationTrack::from_gyro(g);
  const auto back = integrate_gyro(rates_of(truth), truth.samples().front().q);
  ASSERT_EQ(back.size(), truth.samples().size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].t_ns, truth.samples()[i].t_ns);
    EXPECT_LT(angle_between(back[i].q, truth.samples()[i].q), 1e-9);
  }
  // All errors off: the measured track is the truth.
  const OrientationTrack same = corrupted_track(truth, GyroCorruption{}, 3);
  for (std::size_t i = 0; i < back.size(); i += 37) {
    EXPECT_LT(angle_between(same.samples()[i].q, truth.samples()[i].q), 1e-9);
  }
}

TEST(GyroCorruption, WhiteNoiseHasTheAskedDeviation) {
  const auto g = still(100.0);  // 20001 samples
  const GyroCorruption c = parse_gyro_corruption("noise=0.4");
  const auto m = corrupt_gyro(g, c, 1);
  for (int axis = 0; axis < 3; ++axis) {
    double s = 0, s2 = 0;
    for (const GyroSample& x : m) {
      s += x.omega[axis] * kDeg;
      s2 += x.omega[axis] * kDeg * x.omega[axis] * kDeg;
    }
    const double n = static_cast<double>(m.size());
    const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
    EXPECT_NEAR(sd, 0.4, 0.4 * 0.03) << "axis " << axis;
    EXPECT_NEAR(mean, 0.0, 4 * 0.4 / std::sqrt(n)) << "axis " << axis;
  }
  EXPECT_EQ(m[123].t_ns, g[123].t_ns);  // no offset asked: the stamps are kept
}

TEST(GyroCorruption, BiasAndItsWalkHaveTheAskedDeviations) {
  const auto g = still(4.0);
  const GyroCorruption c = parse_gyro_corruption("bias=0.8,walk=0.5");
  double b0 = 0, d2 = 0;
  const int streams = 1500;
  for (int s = 0; s < streams; ++s) {
    CorruptionDraw draw;
    const auto m = corrupt_gyro(g, c, static_cast<std::uint64_t>(s), &draw);
    // Without noise the first sample's rate is the initial bias, the last's bias after 4 s.
    EXPECT_NEAR((m.front().omega * kDeg - draw.initial_bias_dps).norm(), 0.0, 1e-9);
    b0 += m.front().omega.squaredNorm() * kDeg * kDeg;
    d2 += (m.back().omega - m.front().omega).squaredNorm() * kDeg * kDeg;
  }
  const double n = 3.0 * streams;                         // per axis
  EXPECT_NEAR(std::sqrt(b0 / n), 0.8, 0.8 * 0.06);        // σ of the initial bias
  EXPECT_NEAR(std::sqrt(d2 / n), 0.5 * 2.0, 1.0 * 0.06);  // walk · √(4 s)
}

TEST(GyroCorruption, TimeOffsetIsUniformAndShiftsTheMeasuredPath) {
  const GyroCorruption c = parse_gyro_corruption("offset=25");
  const auto g = log_of(3.0, [](double t) {
    return Eigen::Vector3d(30 * std::sin(6 * t), 20 * std::cos(4 * t), -15 * std::sin(9 * t));
  });
  double lo = 1e9, hi = -1e9, s2 = 0;
  const int streams = 3000;
  for (int s = 0; s < streams; ++s) {
    CorruptionDraw draw;
    const auto m = corrupt_gyro(g, c, static_cast<std::uint64_t>(s), &draw);
    const double ms = static_cast<double>(draw.offset_ns) * 1e-6;
    lo = std::min(lo, ms);
    hi = std::max(hi, ms);
    s2 += ms * ms;
    EXPECT_EQ(m[5].t_ns, g[5].t_ns + draw.offset_ns);
    EXPECT_EQ(m[5].omega, g[5].omega);
  }
  EXPECT_GE(lo, -25.0);
  EXPECT_LE(hi, 25.0);
  EXPECT_LT(lo, -24.0);
  EXPECT_GT(hi, 24.0);
  EXPECT_NEAR(std::sqrt(s2 / streams), 25.0 / std::sqrt(3.0), 0.6);  // uniform: N/√3
  // The measured orientation is the true one δ earlier: M(t) = T(t − δ).
  const OrientationTrack truth = OrientationTrack::from_gyro(g);
  CorruptionDraw draw;
  const OrientationTrack meas = corrupted_track(truth, c, 11, &draw);
  ASSERT_NE(draw.offset_ns, 0);
  for (TimeNs t = 500'000'000; t < 2'500'000'000; t += 97'000'000) {
    EXPECT_LT(angle_between(meas.at(t).q, truth.at(t - draw.offset_ns).q), 1e-6);
  }
  EXPECT_GT(angle_between(meas.at(1'000'000'000).q, truth.at(1'000'000'000).q), 1e-3);
}

// The viewed camera against the pinhole geometry itself: a world direction imaged by the true
// pose, then warped as dvs_run warps (H = K·R(V)·R(M)⁻¹·K⁻¹), lands where the camera
// viewed_camera(V, M, T) images it.
TEST(GyroCorruption, ViewedCameraIsWhatTheWarpShows) {
  const Eigen::Matrix3d k{{500, 0, 320}, {0, 500, 180}, {0, 0, 1}};
  const Quat t = Quat::from_axis_angle(Eigen::Vector3d(0.3, 1, 0.1).normalized(), 0.2);
  const Quat m = Quat::from_axis_angle(Eigen::Vector3d(1, -0.2, 0.4).normalized(), 0.05) * t;
  const Quat v = Quat::from_axis_angle(Eigen::Vector3d(0, 1, 0.3).normalized(), 0.03) * m;
  const Quat e = viewed_camera(v, m, t);
  const auto project = [&](const Eigen::Matrix3d& r, const Eigen::Vector3d& d) {
    const Eigen::Vector3d x = k * r * d;
    return Eigen::Vector2d(x.x() / x.z(), x.y() / x.z());
  };
  const Eigen::Matrix3d h =
      k * to_rotation_matrix(v) * to_rotation_matrix(m).transpose() * k.inverse();
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(0.1, -0.05, 1), Eigen::Vector3d(-0.3, 0.2, 1),
                                   Eigen::Vector3d(0.25, 0.15, 1)}) {
    const Eigen::Vector2d seen = project(to_rotation_matrix(t), d);
    const Eigen::Vector3d warped = h * Eigen::Vector3d(seen.x(), seen.y(), 1.0);
    const Eigen::Vector2d shown(warped.x() / warped.z(), warped.y() / warped.z());
    EXPECT_LT((shown - project(to_rotation_matrix(e), d)).norm(), 1e-9);
  }
  // And a wrong order would not pass: M* ⊗ T ⊗ V differs here by more than a pixel.
  const Quat wrong = normalized(conjugate(m) * t * v);
  EXPECT_GT((project(to_rotation_matrix(wrong), Eigen::Vector3d(0.1, -0.05, 1)) -
             project(to_rotation_matrix(e), Eigen::Vector3d(0.1, -0.05, 1)))
                .norm(),
            1.0);
}

}  // namespace
}  // namespace dvs::core::training
