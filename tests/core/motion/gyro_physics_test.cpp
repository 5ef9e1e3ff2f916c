// The gyro sign checked against physics, not against dvs's own writers: a camera that turns with
// a known body rate is simulated with rotation matrices (its axes, in the world, rotated about
// themselves), a fixed world point is projected through a pinhole, and the image motion is
// compared with what dvs's integrators (double and Q2.30) predict.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "dvs/core/fixed/fixed_convert.hpp"
#include "dvs/core/fixed/fixed_gyro_integration.hpp"
#include "dvs/core/motion/gyro_integration.hpp"

namespace dvs::core {
namespace {

constexpr double kFocal = 1000.0;

// Camera-to-world rotation after turning at body rate omega (camera frame: x right, y down,
// z forward) for `seconds`: each step turns the camera's axes about its own current axis.
Eigen::Matrix3d camera_to_world(const Eigen::Vector3d& omega, double seconds, int steps) {
  Eigen::Matrix3d c = Eigen::Matrix3d::Identity();
  const double dt = seconds / steps;
  for (int i = 0; i < steps; ++i) {
    c = c * Eigen::AngleAxisd(omega.norm() * dt, omega.normalized()).toRotationMatrix();
  }
  return c;
}

// Pixel offset from the principal point of world point X seen by a camera with camera-to-world C.
Eigen::Vector2d project(const Eigen::Matrix3d& camera_to_world, const Eigen::Vector3d& x) {
  const Eigen::Vector3d p = camera_to_world.transpose() * x;
  return {kFocal * p.x() / p.z(), kFocal * p.y() / p.z()};
}

std::vector<GyroSample> constant(const Eigen::Vector3d& omega, double seconds, int steps) {
  std::vector<GyroSample> g;
  for (int i = 0; i <= steps; ++i) {
    g.push_back({static_cast<TimeNs>(std::llround(i * seconds / steps * 1e9)), omega});
  }
  return g;
}

// Where dvs says the point is: x = K R(q) X with R(q) world→camera.
Eigen::Vector2d project_dvs(const Quat& q, const Eigen::Vector3d& x) {
  const Eigen::Vector3d p = to_rotation_matrix(q) * x;
  return {kFocal * p.x() / p.z(), kFocal * p.y() / p.z()};
}

struct Case {
  const char* what;
  Eigen::Vector3d omega;     // rad/s, body frame
  Eigen::Vector3d world;     // a world point (the camera starts aligned with the world)
  Eigen::Vector2d expected;  // the sign of its image motion, worked out by hand
};

// +ω_y turns the forward axis towards the right (z → x): a pan right, the scene moves left.
// +ω_x turns forward towards up (z → −y): a tilt up, the scene moves down.
// +ω_z turns right towards down (x → y): the camera rolls clockwise as seen from behind it, so
// the image turns counter-clockwise: a point right of centre moves up.
const Case kCases[] = {
    {"pan right", {0, 0.5, 0}, {0, 0, 1}, {-1, 0}},
    {"tilt up", {0.5, 0, 0}, {0, 0, 1}, {0, 1}},
    {"roll", {0, 0, 0.5}, {0.3, 0, 1}, {0, -1}},
};

TEST(GyroPhysics, PointMovesTheWayPhysicsSays) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.what);
    const double seconds = 0.2;  // 0.1 rad
    const Eigen::Vector2d start = project(Eigen::Matrix3d::Identity(), c.world);
    const Eigen::Vector2d moved = project(camera_to_world(c.omega, seconds, 1000), c.world) - start;
    // The simulation itself goes the hand-worked way (more than 20 px at f = 1000).
    for (int a = 0; a < 2; ++a) {
      if (c.expected[a] == 0) {
        EXPECT_LT(std::abs(moved[a]), 0.1 * moved.norm());  // the other axis barely moves
      } else {
        EXPECT_GT(moved[a] * c.expected[a], 20.0);
      }
    }
    const auto poses = integrate_gyro(constant(c.omega, seconds, 200));
    const Eigen::Vector2d dvs_moved = project_dvs(poses.back().q, c.world) - start;
    EXPECT_LT((dvs_moved - moved).norm(), 1e-6)
        << dvs_moved.transpose() << " vs " << moved.transpose();
  }
}

TEST(GyroPhysics, CombinedRatesMatchTheMatrixSimulation) {
  // Non-commuting axes over a long turn: the order of the products is observable.
  const Eigen::Vector3d omega(0.7, -1.1, 0.4);
  const double seconds = 1.5;
  const int steps = 3000;
  const Eigen::Matrix3d c = camera_to_world(omega, seconds, steps);
  const auto poses = integrate_gyro(constant(omega, seconds, steps));
  EXPECT_LT((to_rotation_matrix(poses.back().q) - c.transpose()).norm(), 1e-9);

  // A time-varying rate: the simulation steps with the rate of the interval's end sample, as
  // integrate_gyro applies ω_i over (t_{i−1}, t_i].
  std::vector<GyroSample> g;
  Eigen::Matrix3d cv = Eigen::Matrix3d::Identity();
  for (int i = 0; i <= steps; ++i) {
    const double t = i * 0.001;
    const Eigen::Vector3d w(std::sin(7 * t), 0.5 * std::cos(3 * t), -0.8 * t);
    g.push_back({static_cast<TimeNs>(i) * 1'000'000, w});
    if (i > 0) {
      cv = cv * Eigen::AngleAxisd(w.norm() * 0.001, w.normalized()).toRotationMatrix();
    }
  }
  const auto varying = integrate_gyro(g);
  EXPECT_LT((to_rotation_matrix(varying.back().q) - cv.transpose()).norm(), 1e-9);
}

TEST(GyroPhysics, FixedPointIntegratorTurnsTheSameWay) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.what);
    const double seconds = 0.2;
    const auto gyro = constant(c.omega, seconds, 200);
    std::vector<fx::GyroSampleQ> q;
    for (const auto& s : gyro) {
      q.push_back(fx::to_fixed(s));
    }
    std::vector<fx::TimedQuatQ30> out(q.size());
    ASSERT_EQ(fx::integrate_gyro_fixed(q, out), fx::FixedStepStatus::kOk);
    const Eigen::Vector2d start = project(Eigen::Matrix3d::Identity(), c.world);
    const Eigen::Vector2d moved = project(camera_to_world(c.omega, seconds, 1000), c.world) - start;
    const Eigen::Vector2d fixed_moved = project_dvs(fx::to_double(out.back().q), c.world) - start;
    // Q7.25 rates and Q2.30 steps: within 1e-3 px at f = 1000 over 200 steps.
    EXPECT_LT((fixed_moved - moved).norm(), 1e-3);
  }
}

}  // namespace
}  // namespace dvs::core
