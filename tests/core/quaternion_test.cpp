#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "dvs/core/quaternion.hpp"

namespace dvs::core {
namespace {

Quat random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return normalized({n(rng), n(rng), n(rng), n(rng)});
}

TEST(Quaternion, HamiltonProductComposesRotationMatrices) {
  std::mt19937 rng(7);
  for (int i = 0; i < 100; ++i) {
    const Quat p = random_rotation(rng);
    const Quat q = random_rotation(rng);
    const Eigen::Matrix3d lhs = to_rotation_matrix(p * q);
    const Eigen::Matrix3d rhs = to_rotation_matrix(p) * to_rotation_matrix(q);
    EXPECT_LT((lhs - rhs).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Quaternion, AxisAngleMatchesRightHandedRotation) {
  // 90 degrees about z takes the x axis to the y axis.
  const Quat q = Quat::from_axis_angle(Eigen::Vector3d::UnitZ(), std::numbers::pi / 2);
  const Eigen::Vector3d v = to_rotation_matrix(q) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(v.x(), 0.0, 1e-12);
  EXPECT_NEAR(v.y(), 1.0, 1e-12);
  EXPECT_NEAR(v.z(), 0.0, 1e-12);
}

TEST(Quaternion, AngleBetweenIgnoresSignAndNormalizeHandlesZero) {
  const Quat q = Quat::from_axis_angle(Eigen::Vector3d(1, 2, 3), 0.3);
  const Quat minus_q{-q.x, -q.y, -q.z, -q.w};
  EXPECT_NEAR(angle_between(q, minus_q), 0.0, 1e-12);
  EXPECT_NEAR(angle_between(q, Quat::identity()), 0.3, 1e-12);
  EXPECT_GE(canonical(minus_q).w, 0.0);
  const Quat z = normalized({0, 0, 0, 0});
  EXPECT_EQ(z.w, 1.0);
}

}  // namespace
}  // namespace dvs::core
