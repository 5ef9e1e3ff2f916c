#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

#include "dvs/core/fixed/fixed_convert.hpp"
#include "dvs/core/fixed/fixed_gyro_integration.hpp"
#include "dvs/core/geometry/quat_interpolation.hpp"
#include "dvs/core/motion/gyro_integration.hpp"
#include "dvs/core/motion/orientation_track.hpp"

namespace dvs::core {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// 60 s of gyro at `rate_hz`. kConstant: 20 rad/s about a fixed oblique axis (the worst case for
// a rounding bias: the same Δq every step). kWandering: each axis a seeded sum of sinusoids,
// clipped so that |ω| <= 20 rad/s.
enum class Motion { kConstant, kWandering };

std::vector<GyroSample> make_gyro(Motion motion, int rate_hz, unsigned seed) {
  const int n = 60 * rate_hz + 1;
  const TimeNs dt = 1'000'000'000 / rate_hz;
  std::vector<GyroSample> s(static_cast<std::size_t>(n));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.2, 7.0), phase(0, 2 * std::numbers::pi),
      amp(2.0, 9.0);
  double f[3][3], p[3][3], a[3][3];
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 3; ++k) {
      f[c][k] = freq(rng);
      p[c][k] = phase(rng);
      a[c][k] = amp(rng);
    }
  }
  const Eigen::Vector3d axis = Eigen::Vector3d(0.37, -0.61, 0.70).normalized();
  for (int i = 0; i < n; ++i) {
    const double t = i * static_cast<double>(dt) * 1e-9;
    Eigen::Vector3d w = 20.0 * axis;
    if (motion == Motion::kWandering) {
      for (int c = 0; c < 3; ++c) {
        w[c] = 0;
        for (int k = 0; k < 3; ++k) {
          w[c] += a[c][k] * std::sin(2 * std::numbers::pi * f[c][k] * t + p[c][k]);
        }
      }
      if (w.norm() > 20.0) {
        w *= 20.0 / w.norm();
      }
    }
    s[static_cast<std::size_t>(i)] = {i * dt, w};
  }
  return s;
}

struct Errors {
  double max_deg = 0;
  double final_deg = 0;
};

Errors fixed_vs_double(const std::vector<GyroSample>& gyro, bool error_feedback) {
  const auto reference = integrate_gyro(gyro);
  fx::FixedIntegratorOptions options;
  options.error_feedback = error_feedback;
  fx::FixedGyroIntegrator integrator({}, options);
  Errors e;
  for (std::size_t i = 0; i < gyro.size(); ++i) {
    bool saturated = false;
    const fx::FixedStepStatus s = integrator.push(fx::to_fixed(gyro[i], &saturated));
    EXPECT_FALSE(saturated);
    EXPECT_TRUE(s == fx::FixedStepStatus::kOk || s == fx::FixedStepStatus::kFirstSample);
    const double err = angle_between(fx::to_double(integrator.last().q), reference[i].q) * kDeg;
    e.max_deg = std::max(e.max_deg, err);
    e.final_deg = err;
  }
  return e;
}

struct Case {
  Motion motion;
  int rate_hz;
};

class FixedIntegration : public ::testing::TestWithParam<Case> {};

TEST_P(FixedIntegration, SixtySecondsStayWithinAThousandthOfADegree) {
  const Case c = GetParam();
  const auto gyro = make_gyro(c.motion, c.rate_hz, 1234);
  const Errors with = fixed_vs_double(gyro, true);
  const Errors without = fixed_vs_double(gyro, false);
  std::cout << "[fixed integration] "
            << (c.motion == Motion::kConstant ? "constant 20 rad/s" : "wandering <= 20 rad/s")
            << " @ " << c.rate_hz << " Hz, 60 s: max error " << with.max_deg
            << " deg with error feedback, " << without.max_deg << " deg without\n";
  RecordProperty("max_error_deg", std::to_string(with.max_deg));
  RecordProperty("max_error_deg_without_feedback", std::to_string(without.max_deg));
  EXPECT_LT(with.max_deg, 0.001);
  if (c.motion == Motion::kConstant) {
    // The same Δq every step: without the carried residual its rounding adds up.
    EXPECT_GT(without.max_deg, with.max_deg);
  }
}

INSTANTIATE_TEST_SUITE_P(Rates, FixedIntegration,
                         ::testing::Values(Case{Motion::kConstant, 200},
                                           Case{Motion::kConstant, 1000},
                                           Case{Motion::kWandering, 200},
                                           Case{Motion::kWandering, 1000}));

TEST(FixedDeltaQuat, MatchesDoubleForSmallAndLargeAngles) {
  for (double rate : {1e-3, 0.5, 20.0, 63.0}) {
    for (TimeNs dt : {TimeNs{1'000}, TimeNs{1'000'000}, TimeNs{5'000'000}, TimeNs{100'000'000},
                      TimeNs{2'000'000'000}, fx::kMaxStepNs}) {
      const Eigen::Vector3d w = rate * Eigen::Vector3d(0.6, -0.48, 0.64);
      const fx::GyroSampleQ q = fx::to_fixed(GyroSample{0, w});
      // Reference from the quantized rate, so only Δq's own computation is measured.
      const Eigen::Vector3d wq(fx::rate_from_q25(q.wx), fx::rate_from_q25(q.wy),
                               fx::rate_from_q25(q.wz));
      const double half = 0.5 * wq.norm() * static_cast<double>(dt) * 1e-9;
      const Eigen::Vector3d axis = wq.normalized();
      const fx::QuatQ60 d = fx::delta_quat_q60(q.wx, q.wy, q.wz, dt);
      const double scale = std::ldexp(1.0, -60);
      // Long-angle cases go through halving and squaring; double's own sin/cos of a large
      // argument limits the comparison there.
      const double tol = half > 1 ? 1e-13 * half : 1e-15;
      EXPECT_NEAR(static_cast<double>(d.w) * scale, std::cos(half), tol) << rate << " " << dt;
      EXPECT_NEAR(static_cast<double>(d.x) * scale, std::sin(half) * axis.x(), tol)
          << rate << " " << dt;
      EXPECT_NEAR(static_cast<double>(d.z) * scale, std::sin(half) * axis.z(), tol)
          << rate << " " << dt;
    }
  }
}

TEST(FixedIntegrator, RefusesBadTimeAndLongGapsLeavingStateUnchanged) {
  fx::FixedGyroIntegrator integrator;
  EXPECT_EQ(integrator.push({100, 0, 0, 0}), fx::FixedStepStatus::kFirstSample);
  EXPECT_EQ(integrator.push({200, 1 << 25, 0, 0}), fx::FixedStepStatus::kOk);
  const fx::TimedQuatQ30 before = integrator.last();
  EXPECT_EQ(integrator.push({200, 1 << 25, 0, 0}), fx::FixedStepStatus::kNonIncreasingTime);
  EXPECT_EQ(integrator.push({150, 1 << 25, 0, 0}), fx::FixedStepStatus::kNonIncreasingTime);
  EXPECT_EQ(integrator.push({200 + fx::kMaxStepNs + 1, 1 << 25, 0, 0}),
            fx::FixedStepStatus::kStepTooLong);
  EXPECT_EQ(integrator.push({INT64_MAX, 1 << 25, 0, 0}), fx::FixedStepStatus::kStepTooLong);
  EXPECT_EQ(integrator.last().t_ns, before.t_ns);
  EXPECT_EQ(integrator.last().q.x, before.q.x);
  // The largest rates and the longest step still give a unit quaternion.
  EXPECT_EQ(integrator.push({200 + fx::kMaxStepNs, INT32_MAX, INT32_MIN, INT32_MAX}),
            fx::FixedStepStatus::kOk);
  EXPECT_NEAR(norm(fx::to_double(integrator.last().q)), 1.0, 1e-8);

  std::vector<fx::GyroSampleQ> samples = {{0, 0, 0, 0}, {10, 0, 0, 0}, {5, 0, 0, 0}};
  std::vector<fx::TimedQuatQ30> out(samples.size());
  std::uint64_t failed = 99;
  EXPECT_EQ(fx::integrate_gyro_fixed(samples, out, &failed),
            fx::FixedStepStatus::kNonIncreasingTime);
  EXPECT_EQ(failed, 2u);
}

TEST(FixedIntegrator, SaturatingRateConversionIsReported) {
  bool saturated = false;
  const fx::GyroSampleQ q = fx::to_fixed(GyroSample{0, {70.0, 0.0, -1.0}}, &saturated);
  EXPECT_TRUE(saturated);
  EXPECT_EQ(q.wx, INT32_MAX);
}

TEST(FixedLookup, NlerpLookupMatchesDoubleAndClamps) {
  const auto gyro = make_gyro(Motion::kWandering, 200, 77);
  const std::vector<GyroSample> head(gyro.begin(), gyro.begin() + 2001);
  const auto track = OrientationTrack::from_gyro(head, InterpolationMethod::kNlerp);
  std::vector<fx::GyroSampleQ> q;
  for (const auto& s : head) {
    q.push_back(fx::to_fixed(s));
  }
  std::vector<fx::TimedQuatQ30> poses(q.size());
  ASSERT_EQ(fx::integrate_gyro_fixed(q, poses), fx::FixedStepStatus::kOk);
  double worst = 0;
  for (TimeNs t = 1'234'567; t < 10'000'000'000; t += 7'654'321) {
    const fx::FixedPoseLookup f = fx::orientation_at_fixed(poses, t);
    ASSERT_EQ(f.status, fx::FixedLookupStatus::kInside);
    worst = std::max(worst, angle_between(fx::to_double(f.q), track.at(t).q) * kDeg);
  }
  std::cout << "[fixed lookup] max nlerp lookup error vs double nlerp: " << worst << " deg\n";
  EXPECT_LT(worst, 1e-4);
  EXPECT_EQ(fx::orientation_at_fixed(poses, -1).status, fx::FixedLookupStatus::kClampedBefore);
  const fx::FixedPoseLookup after = fx::orientation_at_fixed(poses, 20'000'000'000);
  EXPECT_EQ(after.status, fx::FixedLookupStatus::kClampedAfter);
  EXPECT_EQ(after.q.x, poses.back().q.x);
  EXPECT_EQ(fx::orientation_at_fixed({}, 0).status, fx::FixedLookupStatus::kEmpty);
}

TEST(FixedLookup, OisLinearInterpolation) {
  const std::vector<fx::OisSampleQ> ois = {{0, 0, 4096}, {100, 4096, -4096}};
  const fx::FixedOisLookup mid = fx::ois_at_fixed(ois, 25);
  EXPECT_EQ(mid.ox, 1024);
  EXPECT_EQ(mid.oy, 2048);
  EXPECT_EQ(fx::ois_at_fixed(ois, 101).status, fx::FixedLookupStatus::kClampedAfter);
  EXPECT_EQ(fx::ois_at_fixed({}, 0).status, fx::FixedLookupStatus::kEmpty);
}

}  // namespace
}  // namespace dvs::core
