#include "dvs/core/lens/lens_model.hpp"
#include "test_lenses.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

namespace dvs::core {
namespace {

const Intrinsics kFrame = test::kActionFrame;

using test::action_fisheye;
using test::phone_standard;

// Rays over the field of a lens: angles from the optical axis up to max_theta, all azimuths.
std::vector<Eigen::Vector3d> rays(double max_theta) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i <= 20; ++i) {
    const double theta = max_theta * i / 20.0;
    for (int j = 0; j < 16; ++j) {
      const double phi = 2.0 * M_PI * j / 16.0 + 0.1;
      out.emplace_back(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                       std::cos(theta));
    }
  }
  return out;
}

void expect_round_trips(const LensModel& lens, double max_theta) {
  double worst_px = 0.0, worst_rad = 0.0;
  int max_iterations = 0;
  for (const auto& ray : rays(max_theta)) {
    const auto px = lens.project(ray);
    ASSERT_TRUE(px.has_value()) << ray.transpose();
    const Unprojection u = lens.unproject(*px);
    ASSERT_TRUE(u.converged) << ray.transpose() << " residual " << u.residual_px;
    max_iterations = std::max(max_iterations, u.iterations);
    worst_rad = std::max(worst_rad, std::acos(std::clamp(u.ray.dot(ray), -1.0, 1.0)));
    worst_px = std::max(worst_px, (*lens.project(u.ray) - *px).norm());
  }
  // Newton to 1e-9 px; acos of a dot product near 1 resolves only ~1e-8 rad.
  EXPECT_LT(worst_px, 1e-8);
  EXPECT_LT(worst_rad, 3e-8);
  EXPECT_LE(max_iterations, LensInverseOptions{}.max_iterations);
  if (!lens.is_pinhole()) {
    EXPECT_GT(max_iterations, 1);  // it did iterate
  }
}

TEST(LensModel, PinholeIsKTimesTheNormalizedPoint) {
  const LensModel lens = LensModel::pinhole(kFrame);
  const auto px = lens.project({0.2, -0.1, 2.0});
  ASSERT_TRUE(px);
  EXPECT_NEAR(px->x(), 600.0 * 0.1 + 642.0, 1e-12);
  EXPECT_NEAR(px->y(), 598.0 * -0.05 + 357.0, 1e-12);
  EXPECT_FALSE(lens.project({0.0, 0.0, -1.0}));
  expect_round_trips(lens, 1.2);
}

TEST(LensModel, FisheyeWithoutCoefficientsIsEquidistant) {
  const LensModel lens = LensModel::fisheye(kFrame, {0, 0, 0, 0});
  const double theta = 1.3;  // 74.5 degrees
  const auto px = lens.project({std::sin(theta), 0.0, std::cos(theta)});
  ASSERT_TRUE(px);
  EXPECT_NEAR(px->x() - kFrame.cx, kFrame.fx * theta, 1e-9);
  // Beyond 90 degrees is still imaged.
  EXPECT_TRUE(lens.project({1.0, 0.0, -0.2}));
}

TEST(LensModel, FisheyeAndRadialTangentialRoundTripInDoublePrecision) {
  expect_round_trips(action_fisheye(), 1.5);  // 86 degrees off axis
  expect_round_trips(phone_standard(), 0.75);
}

TEST(LensModel, DistortionJacobianMatchesFiniteDifferences) {
  for (const LensModel& lens : {action_fisheye(), phone_standard()}) {
    for (const Eigen::Vector2d& p :
         {Eigen::Vector2d(0.31, -0.22), Eigen::Vector2d(-0.6, 0.45), Eigen::Vector2d(1e-3, 2e-3)}) {
      Eigen::Matrix2d j;
      lens.distort(p, &j);
      const double h = 1e-6;
      for (int c = 0; c < 2; ++c) {
        Eigen::Vector2d e = Eigen::Vector2d::Zero();
        e[c] = h;
        const Eigen::Vector2d fd = (lens.distort(p + e) - lens.distort(p - e)) / (2 * h);
        EXPECT_NEAR(j(0, c), fd.x(), 1e-7) << lens.describe();
        EXPECT_NEAR(j(1, c), fd.y(), 1e-7) << lens.describe();
      }
    }
  }
}

TEST(LensModel, FoldedPolynomialIsRefusedBeyondItsValidRadius) {
  // theta_d = theta (1 - 0.3 theta^2) stops growing at theta = 1/sqrt(0.9) = 1.054.
  const LensModel lens = LensModel::fisheye(kFrame, {-0.3, 0, 0, 0});
  EXPECT_NEAR(lens.valid_radius(), 1.0 / std::sqrt(0.9), 1e-9);
  EXPECT_TRUE(lens.project({std::sin(1.0), 0, std::cos(1.0)}));
  EXPECT_FALSE(lens.project({std::sin(1.2), 0, std::cos(1.2)}));
  // A pixel beyond the largest imaged radius has no ray: not converged, never a NaN.
  const double td_max = lens.fisheye_theta_d(lens.valid_radius());
  const Unprojection u = lens.unproject({kFrame.cx + 1.2 * td_max * kFrame.fx, kFrame.cy});
  EXPECT_FALSE(u.converged);
  EXPECT_TRUE(u.ray.allFinite());
  // Radial-tangential with a negative k1 folds too.
  const LensModel rt = LensModel::radial_tangential(kFrame, {-0.4, 0.0, 0.0, 0.0, 0.0});
  EXPECT_NEAR(rt.valid_radius(), std::sqrt(1.0 / 1.2), 1e-9);
  EXPECT_FALSE(rt.project({1.0, 0.0, 1.0}));
}

TEST(LensModel, ScalesZoomsAndShiftsItsIntrinsicsOnly) {
  const LensModel lens = action_fisheye();
  const LensModel half = lens.scaled_to(640, 360);
  EXPECT_DOUBLE_EQ(half.intrinsics().fx, 300.0);
  EXPECT_DOUBLE_EQ(half.intrinsics().cy, 178.5);
  EXPECT_EQ(half.coeffs(), lens.coeffs());
  const Eigen::Vector3d ray(0.3, -0.2, 0.9);
  // The same ray lands on the same relative position of the frame.
  EXPECT_NEAR(half.project(ray)->x(), 0.5 * lens.project(ray)->x(), 1e-9);
  EXPECT_DOUBLE_EQ(lens.zoomed(1.5).intrinsics().fx, 900.0);
  EXPECT_DOUBLE_EQ(lens.shifted(2.0, -3.0).intrinsics().cy, 354.0);
}

TEST(LensModel, RefusesBadIntrinsicsAndCoefficients) {
  EXPECT_THROW(LensModel::pinhole({0.0, 1.0, 0, 0, 10, 10}), std::invalid_argument);
  EXPECT_THROW(LensModel::fisheye(kFrame, {NAN, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(LensModel::pinhole({1.0, 1.0, 0, 0, 0, 10}), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::core
