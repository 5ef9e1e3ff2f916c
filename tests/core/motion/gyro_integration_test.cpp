#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "dvs/core/motion/gyro_integration.hpp"
#include "dvs/core/motion/orientation_track.hpp"

namespace dvs::core {
namespace {

std::vector<GyroSample> constant_rate(const Eigen::Vector3d& omega, TimeNs dt, int n) {
  std::vector<GyroSample> s(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    s[static_cast<std::size_t>(i)] = {i * dt, omega};
  }
  return s;
}

TEST(GyroIntegration, ConstantRateMatchesClosedForm) {
  const Eigen::Vector3d omega(1.0, -2.0, 0.5);
  const auto gyro = constant_rate(omega, 5'000'000, 2001);  // 10 s at 200 Hz
  const auto poses = integrate_gyro(gyro);
  ASSERT_EQ(poses.size(), gyro.size());
  EXPECT_EQ(poses[0].t_ns, 0);
  EXPECT_LT(angle_between(poses[0].q, Quat::identity()), 1e-15);
  for (std::size_t i = 0; i < poses.size(); i += 97) {
    const double t = static_cast<double>(poses[i].t_ns) * 1e-9;
    // World→camera turns against the body rate (gyro_integration.hpp).
    const Quat expected = Quat::from_axis_angle(omega, -omega.norm() * t);
    EXPECT_LT(angle_between(poses[i].q, expected), 1e-10) << "i = " << i;
  }
}

TEST(GyroIntegration, RateAppliesOverTheIntervalBeforeItsSample) {
  // Sample 1 carries 1 rad/s about z for 0.1 s; sample 2 carries 0 over the next 0.1 s.
  const std::vector<GyroSample> gyro = {
      {0, {9, 9, 9}}, {100'000'000, {0, 0, 1}}, {200'000'000, {0, 0, 0}}};
  const auto poses = integrate_gyro(gyro);
  const Quat expected = Quat::from_axis_angle(Eigen::Vector3d::UnitZ(), -0.1);
  EXPECT_LT(angle_between(poses[1].q, expected), 1e-14);
  EXPECT_LT(angle_between(poses[2].q, expected), 1e-14);
}

TEST(GyroIntegration, UsesDesignFormulaLeftMultiplied) {
  // q_i = Δq* ⊗ q_{i−1}: two different axes do not commute, so the order is observable.
  const std::vector<GyroSample> gyro = {
      {0, {0, 0, 0}}, {1'000'000'000, {1, 0, 0}}, {2'000'000'000, {0, 1, 0}}};
  const auto poses = integrate_gyro(gyro);
  const Quat expected = Quat::from_axis_angle(Eigen::Vector3d::UnitY(), -1.0) *
                        Quat::from_axis_angle(Eigen::Vector3d::UnitX(), -1.0);
  EXPECT_LT(angle_between(poses[2].q, expected), 1e-14);
}

TEST(GyroIntegration, RejectsNonIncreasingTimeAndNonFiniteRates) {
  const std::vector<GyroSample> dup = {{0, {0, 0, 0}}, {10, {0, 0, 0}}, {10, {0, 0, 0}}};
  try {
    integrate_gyro(dup);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 2"), std::string::npos) << e.what();
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<GyroSample> bad = {{0, {0, 0, 0}}, {10, {0, nan, 0}}};
  EXPECT_THROW(integrate_gyro(bad), std::invalid_argument);
  GyroIntegrator integrator;
  integrator.push({5, {0, 0, 0}});
  EXPECT_THROW(integrator.push({4, {0, 0, 0}}), std::invalid_argument);
}

TEST(OrientationTrack, InterpolatesBetweenSamplesAndClampsOutside) {
  const Eigen::Vector3d omega(0.0, 3.0, 0.0);
  const auto track = OrientationTrack::from_gyro(constant_rate(omega, 5'000'000, 201));
  // Constant rate: slerp between samples is exact.
  for (TimeNs t : {TimeNs{1}, TimeNs{2'345'678}, TimeNs{777'777'777}, TimeNs{999'999'999}}) {
    const PoseLookup p = track.at(t);
    EXPECT_EQ(p.status, LookupStatus::kInside);
    const Quat expected = Quat::from_axis_angle(omega, -3.0 * static_cast<double>(t) * 1e-9);
    EXPECT_LT(angle_between(p.q, expected), 1e-11) << t;
  }
  const PoseLookup before = track.at(-5);
  EXPECT_EQ(before.status, LookupStatus::kClampedBefore);
  EXPECT_LT(angle_between(before.q, track.samples().front().q), 1e-15);
  const PoseLookup after = track.at(1'400'000'000);
  EXPECT_EQ(after.status, LookupStatus::kClampedAfter);
  EXPECT_LT(angle_between(after.q, track.samples().back().q), 1e-15);
  EXPECT_GT(angle_between(after.q, Quat::identity()), 1.0) << "never identity outside the log";
  EXPECT_EQ(OrientationTrack().at(0).status, LookupStatus::kEmpty);
}

TEST(OrientationTrack, RelativeRotationMapsCameraFrames) {
  const Eigen::Vector3d omega(0.0, 0.0, 2.0);
  const auto track = OrientationTrack::from_gyro(constant_rate(omega, 1'000'000, 1001));
  const PoseLookup rel = track.relative(100'000'000, 350'000'000);
  EXPECT_EQ(rel.status, LookupStatus::kInside);
  EXPECT_LT(angle_between(rel.q, Quat::from_axis_angle(omega, -0.5)), 1e-11);
  EXPECT_EQ(track.relative(0, 2'000'000'000).status, LookupStatus::kClampedAfter);
}

TEST(OisInterpolation, LinearInsideClampedOutside) {
  const std::vector<OisSample> ois = {{0, 1.0, -2.0}, {100, 3.0, 2.0}, {300, 3.0, 0.0}};
  const OisLookup mid = ois_at(ois, 50);
  EXPECT_EQ(mid.status, LookupStatus::kInside);
  EXPECT_DOUBLE_EQ(mid.ox, 2.0);
  EXPECT_DOUBLE_EQ(mid.oy, 0.0);
  const OisLookup late = ois_at(ois, 200);
  EXPECT_DOUBLE_EQ(late.oy, 1.0);
  EXPECT_EQ(ois_at(ois, 300).status, LookupStatus::kInside);
  const OisLookup after = ois_at(ois, 301);
  EXPECT_EQ(after.status, LookupStatus::kClampedAfter);
  EXPECT_DOUBLE_EQ(after.ox, 3.0);
  EXPECT_EQ(ois_at(ois, -1).status, LookupStatus::kClampedBefore);
  EXPECT_EQ(ois_at({}, 0).status, LookupStatus::kEmpty);
}

}  // namespace
}  // namespace dvs::core
