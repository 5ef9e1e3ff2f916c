#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "dvs/core/geometry/quat_interpolation.hpp"

namespace dvs::core {
namespace {

Quat random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return normalized({n(rng), n(rng), n(rng), n(rng)});
}

Quat negated(const Quat& q) {
  return {-q.x, -q.y, -q.z, -q.w};
}

TEST(QuatInterpolation, SlerpHasConstantAngularSpeed) {
  const Eigen::Vector3d axis(0.3, -0.5, 0.8);
  const Quat a = Quat::from_axis_angle(Eigen::Vector3d(1, 0, 0), 0.4);
  const Quat b = Quat::from_axis_angle(axis, 1.3) * a;
  for (double u : {0.0, 0.1, 0.25, 0.5, 0.77, 1.0}) {
    const Quat expected = Quat::from_axis_angle(axis, 1.3 * u) * a;
    EXPECT_LT(angle_between(slerp(a, b, u), expected), 1e-12) << "u = " << u;
  }
}

TEST(QuatInterpolation, TakesTheShortestArcWhenSignsDiffer) {
  const Quat a = Quat::from_axis_angle(Eigen::Vector3d(0, 0, 1), 0.2);
  const Quat b = negated(Quat::from_axis_angle(Eigen::Vector3d(0, 0, 1), 0.6));
  const Quat mid = Quat::from_axis_angle(Eigen::Vector3d(0, 0, 1), 0.4);
  EXPECT_LT(angle_between(slerp(a, b, 0.5), mid), 1e-12);
  EXPECT_LT(angle_between(nlerp(a, b, 0.5), mid), 1e-12);
}

TEST(QuatInterpolation, NlerpStaysWithinItsDocumentedBoundOfSlerp) {
  std::mt19937 rng(3);
  for (double theta : {0.01, 0.05, 0.1, 0.3}) {
    double worst = 0.0;
    for (int k = 0; k < 20; ++k) {
      const Quat a = random_rotation(rng);
      std::normal_distribution<double> n(0.0, 1.0);
      const Quat b = Quat::from_axis_angle(Eigen::Vector3d(n(rng), n(rng), n(rng)), theta) * a;
      for (int i = 0; i <= 20; ++i) {
        const double u = i / 20.0;
        worst = std::max(worst, angle_between(nlerp(a, b, u), slerp(a, b, u)));
      }
    }
    EXPECT_LE(worst, theta * theta * theta / 200.0) << "theta = " << theta;
    EXPECT_GT(worst, theta * theta * theta / 300.0) << "the bound should be near-tight";
  }
}

TEST(QuatInterpolation, NearlyEqualRotationsDoNotProduceNaN) {
  const Quat a = Quat::from_axis_angle(Eigen::Vector3d(0, 1, 0), 0.3);
  const Quat b = Quat::from_axis_angle(Eigen::Vector3d(0, 1, 0), 0.3 + 1e-12);
  const Quat q = slerp(a, b, 0.3);
  EXPECT_TRUE(std::isfinite(q.x) && std::isfinite(q.w));
  EXPECT_LT(angle_between(q, a), 1e-11);
  EXPECT_LT(angle_between(slerp(a, a, 0.5), a), 1e-15);
}

}  // namespace
}  // namespace dvs::core
