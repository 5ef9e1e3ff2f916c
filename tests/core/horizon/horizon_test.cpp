#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "dvs/core/horizon/gravity_estimator.hpp"
#include "dvs/core/horizon/horizon_lock.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/core/smoothing/path_quality.hpp"
#include "dvs/core/smoothing/pose_path.hpp"

namespace dvs::core::horizon {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kG = 9.80665;
constexpr TimeNs kMs = 1'000'000;

// A hand-held camera walking forward, world frame with "up" = -y: an intended path rolled by
// `tilt_deg` (the user holds it crooked) with a slow pan, plus a walking sway.
Quat true_pose(double t, double tilt_deg) {
  const Eigen::Vector3d intended(0.02 * std::sin(0.4 * t), 0.15 * std::sin(0.25 * t),
                                 tilt_deg * kDeg + 0.3 * kDeg * std::sin(0.3 * t));
  const Eigen::Vector3d sway(
      0.8 * kDeg * std::sin(2 * M_PI * 1.9 * t + 0.3),
      0.6 * kDeg * std::sin(2 * M_PI * 1.9 * t + 1.1),
      1.0 * kDeg * std::sin(2 * M_PI * 0.95 * t + 0.7) + 0.2 * kDeg * std::sin(2 * M_PI * 4.1 * t));
  return normalized(smoothing::rotation_exp(sway) * smoothing::rotation_exp(intended));
}

struct Streams {
  std::vector<GyroSample> gyro;
  std::vector<AccelSample> accel;
};

// Gyro (exact body rates + bias + noise) and accelerometer (gravity + a walking bob of ~1 m/s^2
// + noise) at 200 Hz, both physical, camera frame.
Streams streams(double seconds, double tilt_deg, const Eigen::Vector3d& bias, std::uint64_t seed) {
  Streams s;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double hz = 200.0;
  const Eigen::Vector3d up_world(0.0, -1.0, 0.0);
  Quat previous = true_pose(-1.0 / hz, tilt_deg);
  for (int i = 0; i < static_cast<int>(seconds * hz); ++i) {
    const double t = i / hz;
    const Quat q = true_pose(t, tilt_deg);
    GyroSample g;
    g.t_ns = static_cast<TimeNs>(std::llround(t * 1e9));
    g.omega = smoothing::rotation_log(previous * conjugate(q)) * hz + bias;
    for (int a = 0; a < 3; ++a)
      g.omega[a] += 0.003 * n01(rng);
    s.gyro.push_back(g);
    previous = q;
    // Specific force: up * g + the bob's acceleration (world frame), into the camera.
    const Eigen::Vector3d bob(0.3 * std::sin(2 * M_PI * 0.95 * t),
                              -1.0 * std::sin(2 * M_PI * 1.9 * t),
                              0.4 * std::sin(2 * M_PI * 1.9 * t + 1));
    AccelSample a;
    a.t_ns = g.t_ns;
    a.a = to_rotation_matrix(q) * (kG * up_world + bob);
    for (int k = 0; k < 3; ++k)
      a.a[k] += 0.05 * n01(rng);
    s.accel.push_back(a);
  }
  return s;
}

TEST(Horizon, RollByTurnsTheCameraRollByExactlyThatAngle) {
  const Eigen::Vector3d up = Eigen::Vector3d(0.1, -1.0, 0.2).normalized();
  const Quat q = Quat::from_axis_angle({0.3, 1.0, -0.2}, 0.4);
  for (double delta : {-0.5, -0.01, 0.2, 1.0}) {
    EXPECT_NEAR(camera_roll(roll_by(q, delta), up), camera_roll(q, up) + delta, 1e-12);
  }
  // Level camera: 0; a camera rolled so that up appears to the right: positive.
  EXPECT_NEAR(camera_roll(Quat::identity(), {0, -1, 0}), 0.0, 1e-15);
  EXPECT_GT(camera_roll(Quat::identity(), Eigen::Vector3d(0.1, -1, 0)), 0.0);
}

// With tau = 4 s (the default), after the filter and its integral term settle: a typical
// calibrated phone gyro's bias (0.005 rad/s) keeps the estimate within 0.5 degrees; a large
// uncalibrated one (0.014 rad/s, 0.8 deg/s) within 1 degree.
TEST(Horizon, GravityEstimateFollowsTheCameraThroughSwayBobAndGyroBias) {
  struct Case {
    Eigen::Vector3d bias;
    double from_s, bound_deg;
  };
  for (const Case& c : {Case{Eigen::Vector3d::Zero(), 15.0, 0.5},
                        Case{Eigen::Vector3d(0.004, -0.003, 0.002), 20.0, 0.5},
                        Case{Eigen::Vector3d(0.01, -0.008, 0.005), 30.0, 1.0}}) {
    const Streams s = streams(60.0, 3.0, c.bias, 7);
    const OrientationTrack track = OrientationTrack::from_gyro(s.gyro);
    GravityEstimator est;
    double worst = 0.0, worst_plain = 0.0;
    for (std::size_t i = 0; i < s.accel.size(); ++i) {
      const Quat q = track.at(s.accel[i].t_ns).q;
      est.push(s.accel[i], q);
      const double t = s.accel[i].t_ns * 1e-9;
      if (t < c.from_s) {
        continue;
      }
      // The true up in the camera frame vs the estimate carried into the camera.
      const Eigen::Vector3d truth =
          to_rotation_matrix(true_pose(t, 3.0)) * Eigen::Vector3d(0, -1, 0);
      const Eigen::Vector3d got = to_rotation_matrix(q) * *est.up_world();
      worst = std::max(worst, std::acos(std::clamp(truth.dot(got), -1.0, 1.0)));
      // The raw accelerometer direction, for comparison (the bob tilts it by ~4 degrees).
      worst_plain = std::max(
          worst_plain, std::acos(std::clamp(truth.dot(s.accel[i].a.normalized()), -1.0, 1.0)));
    }
    std::printf("[gravity] bias %.4f rad/s: worst %.3f deg after %.0f s (raw accelerometer %.2f)\n",
                c.bias.norm(), worst / kDeg, c.from_s, worst_plain / kDeg);
    EXPECT_LT(worst / kDeg, c.bound_deg) << "bias " << c.bias.transpose();
    EXPECT_GT(worst_plain / kDeg, 3.0);
    if (c.bias.norm() > 0) {
      // The integral term learnt the drift of the up vector in the biased gyro world.
      EXPECT_GT(est.drift_rate().norm(), 0.3 * std::hypot(c.bias.x(), c.bias.y()));
    }
  }
}

online::OnlineOptions options(double zoom) {
  online::OnlineOptions o;
  o.intrinsics = {252.0, 252.0, 160.0, 90.0, 320, 180};
  o.mesh.rows = 4;
  o.mesh.cols = 5;
  o.mesh.zoom = zoom;
  o.gyro_capacity = 1024;
  return o;
}

struct LockRun {
  std::vector<online::FrameOutput> frames;
  double tilt_deg = 0.0;
  // True up at frame k in the frame the gyro integration lives in. A gyro bias turns that frame
  // away from the true world over time, so it is found from the true and integrated poses at
  // the frame's centre: R(q_int)^T R(q_true) up.
  Eigen::Vector3d up(std::size_t k) const {
    const auto& f = frames[k];
    return to_rotation_matrix(f.real_pose).transpose() *
           (to_rotation_matrix(true_pose(f.timing.centre_ns() * 1e-9, tilt_deg)) *
            Eigen::Vector3d(0, -1, 0));
  }
};

LockRun run_locked(double tilt_deg, double zoom, std::optional<HorizonLockOptions> lock,
                   double seconds = 20.0) {
  const Streams s = streams(seconds, tilt_deg, Eigen::Vector3d(0.004, -0.003, 0.002), 11);
  online::OnlineOptions o = options(zoom);
  o.horizon = lock;
  online::OnlineStabilizer stab(o, std::make_unique<online::ExponentialPredictor>());
  LockRun r;
  r.tilt_deg = tilt_deg;
  TimeNs next_frame = 200 * kMs;
  for (std::size_t i = 0; i < s.gyro.size(); ++i) {
    if (next_frame + 20 * kMs <= s.gyro[i].t_ns && next_frame + 1000 * kMs < s.gyro.back().t_ns) {
      stab.push_frame({next_frame, 10 * kMs, 20 * kMs});
      next_frame += 33'333'333;
    }
    stab.push_gyro(s.gyro[i]);
    stab.push_accel(s.accel[i]);
    while (auto f = stab.pop())
      r.frames.push_back(std::move(*f));
  }
  stab.finish();
  while (auto f = stab.pop())
    r.frames.push_back(std::move(*f));
  return r;
}

TEST(Horizon, LockKeepsAWalkingCameraLevelWithinHalfADegreeInsideTheCrop) {
  const double zoom = 1.3;
  const Intrinsics camera = options(zoom).intrinsics;
  const LockRun off = run_locked(3.0, zoom, std::nullopt);
  const LockRun on = run_locked(3.0, zoom, HorizonLockOptions{});
  ASSERT_EQ(off.frames.size(), on.frames.size());
  double worst_off = 0.0, worst_on = 0.0, worst_crop = 1.0;
  for (std::size_t k = 0; k < on.frames.size(); ++k) {
    if (on.frames[k].timing.centre_ns() < 8'000 * kMs)
      continue;  // the estimate settles
    worst_off = std::max(worst_off, std::abs(camera_roll(off.frames[k].virtual_pose, off.up(k))));
    worst_on = std::max(worst_on, std::abs(camera_roll(on.frames[k].virtual_pose, on.up(k))));
    worst_crop = std::max(
        worst_crop,
        smoothing::frame_crop_needed(on.frames[k].real_pose, on.frames[k].virtual_pose, camera));
    ASSERT_TRUE(on.frames[k].horizon_strength);
    EXPECT_GT(*on.frames[k].horizon_strength, 0.8);
  }
  EXPECT_GT(worst_off / kDeg, 2.0);  // the EIS alone follows the crooked hold
  EXPECT_LT(worst_on / kDeg, 0.5);
  EXPECT_LE(worst_crop, zoom + 2e-5);  // and the crop window stays inside the frame
}

TEST(Horizon, LockYieldsSmoothlyWhenTheRollNeededExceedsTheMargin) {
  // A 12-degree crooked hold and a small crop: the lock cannot level it.
  const double zoom = 1.15;
  const Intrinsics camera = options(zoom).intrinsics;
  HorizonLockOptions lock;
  const LockRun on = run_locked(12.0, zoom, lock, 12.0);
  const LockRun off = run_locked(12.0, zoom, std::nullopt, 12.0);
  double min_strength = 1.0, worst_step = 0.0, worst_crop = 1.0, max_jump_on = 0.0,
         max_jump_off = 0.0;
  for (std::size_t k = 1; k < on.frames.size(); ++k) {
    if (on.frames[k].timing.centre_ns() < 3'000 * kMs)
      continue;
    const double s1 = *on.frames[k].horizon_strength, s0 = *on.frames[k - 1].horizon_strength;
    min_strength = std::min(min_strength, s1);
    worst_step = std::max(worst_step, std::abs(s1 - s0));
    worst_crop = std::max(
        worst_crop,
        smoothing::frame_crop_needed(on.frames[k].real_pose, on.frames[k].virtual_pose, camera));
    max_jump_on = std::max(max_jump_on,
                           angle_between(on.frames[k].virtual_pose, on.frames[k - 1].virtual_pose));
    max_jump_off = std::max(
        max_jump_off, angle_between(off.frames[k].virtual_pose, off.frames[k - 1].virtual_pose));
  }
  EXPECT_LT(min_strength, 0.9);        // it yielded
  EXPECT_LE(worst_crop, zoom + 2e-5);  // the crop won: its window stays inside the frame
  // Smoothly: the strength moves by at most rate x frame interval (plus what the crop forces
  // when the look-ahead did not see it coming, which this motion does not need).
  EXPECT_LE(worst_step, lock.strength_rate_per_s * 0.0334 + 0.02);
  // The roll needed is at most the 12-degree hold plus the sway (~14 degrees): the lock's own
  // ramp turns the output by at most rate x frame interval x 14 degrees per frame.
  EXPECT_LT(max_jump_on, max_jump_off + lock.strength_rate_per_s * 0.0334 * 14.0 * kDeg);
  // It still brings the roll closer to level than no lock.
  double mean_on = 0.0, mean_off = 0.0;
  for (std::size_t k = 0; k < on.frames.size(); ++k) {
    mean_on += std::abs(camera_roll(on.frames[k].virtual_pose, on.up(k)));
    mean_off += std::abs(camera_roll(off.frames[k].virtual_pose, off.up(k)));
  }
  EXPECT_LT(mean_on, mean_off - 1.0 * kDeg * on.frames.size());
}

TEST(Horizon, LockHoldsAGivenRollAndRefusesBadOptions) {
  HorizonLockOptions lock;
  lock.roll_rad = 1.5 * kDeg;
  const LockRun on = run_locked(0.0, 1.3, lock, 12.0);
  double worst = 0.0;
  for (std::size_t k = 0; k < on.frames.size(); ++k) {
    const auto& f = on.frames[k];
    if (f.timing.centre_ns() < 8'000 * kMs)
      continue;
    worst = std::max(worst, std::abs(camera_roll(f.virtual_pose, on.up(k)) - lock.roll_rad));
  }
  EXPECT_LT(worst / kDeg, 0.5);
  HorizonLockOptions bad;
  bad.roll_rad = 4.0;
  EXPECT_THROW(HorizonLock{bad}, std::invalid_argument);
  bad = {};
  bad.gravity.time_constant_s = 0.0;
  EXPECT_THROW(HorizonLock{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace dvs::core::horizon
