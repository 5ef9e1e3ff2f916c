#include "dvs/core/smoothing/path_quality.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace dvs::core::smoothing {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

Intrinsics camera() {
  Intrinsics k;
  k.width = 640;
  k.height = 360;
  k.fx = k.fy = 500.0;
  k.cx = 320.0;
  k.cy = 180.0;
  return k;
}

// 30 fps poses: yaw = pan_rate·t + amp·sin(2π hz t).
PosePath yaw_path(double seconds, double pan_rate, double amp, double hz) {
  PosePath p;
  for (int k = 0; k < static_cast<int>(seconds * 30); ++k) {
    const double t = k / 30.0;
    p.push_back(static_cast<TimeNs>(t * 1e9),
                rotation_exp({0.0, pan_rate * t + amp * std::sin(2 * kPi * hz * t), 0.0}));
  }
  return p;
}

TEST(HighFrequencyJitter, ShakeAboveTheLowPassIsMeasuredInFull) {
  const double amp = 0.01, hz = 6.0;
  const PathJitter j = high_frequency_jitter(yaw_path(10, 0.0, amp, hz), camera());
  // ω_k = 2·amp·sin(π hz / fps)·cos(...): RMS √2·amp·sin(π hz / fps); the 0.25 s low-pass keeps
  // exp(−(2π·6·0.25)²/2) ≈ 1e-19 of a 6 Hz shake.
  const double expected = std::sqrt(2.0) * amp * std::sin(kPi * hz / 30.0) * kDeg;
  EXPECT_NEAR(j.rms_deg, expected, 0.02 * expected);
  EXPECT_NEAR(j.roll_rms_deg, 0.0, 1e-9);
  // A yaw of θ moves the centre by f·θ and the corners by more (f·θ·(1 + x²) horizontally).
  const double centre_px = 500.0 * expected / kDeg;
  EXPECT_GT(j.rms_px, centre_px);
  EXPECT_LT(j.rms_px, 1.6 * centre_px);
  EXPECT_EQ(j.frames, 10 * 30 - 1 - 30);  // 0.5 s cut at each end
}

TEST(HighFrequencyJitter, SteadyPanHasNoJitterAndSlowSwayLittle) {
  EXPECT_LT(high_frequency_jitter(yaw_path(10, 0.3, 0.0, 1.0), camera()).rms_deg, 1e-9);
  // A 0.2 Hz sway keeps 1 − exp(−(2π·0.2·0.25)²/2) ≈ 4.8 % of its frame-to-frame rotation.
  const double amp = 0.05;
  const double rate_rms = std::sqrt(2.0) * amp * std::sin(kPi * 0.2 / 30.0) * kDeg;
  const double sway = high_frequency_jitter(yaw_path(20, 0.0, amp, 0.2), camera()).rms_deg;
  EXPECT_GT(sway, 0.02 * rate_rms);
  EXPECT_LT(sway, 0.08 * rate_rms);
}

TEST(HighFrequencyJitter, RefusesTooShortPathsAndCamerasWithoutFocal) {
  EXPECT_THROW(high_frequency_jitter(yaw_path(0.05, 0, 0, 1), camera()), std::invalid_argument);
  EXPECT_THROW(high_frequency_jitter(yaw_path(0.6, 0, 0, 1), camera()), std::invalid_argument);
  Intrinsics bad = camera();
  bad.fx = 0;
  EXPECT_THROW(high_frequency_jitter(yaw_path(5, 0, 0, 1), bad), std::invalid_argument);
}

// Whether the output window at `zoom` fits, checked on 400 points per edge (the function under
// test uses 16).
bool fits_densely(const Quat& real, const Quat& virt, const Intrinsics& k, double zoom) {
  const Eigen::Matrix3d rel = to_rotation_matrix(real) * to_rotation_matrix(virt).transpose();
  for (int s = 0; s <= 400; ++s) {
    const double a = s / 400.0;
    const double uv[4][2] = {{a * k.width, 0},
                             {a * k.width, double(k.height)},
                             {0, a * k.height},
                             {double(k.width), a * k.height}};
    for (const auto& p : uv) {
      const Eigen::Vector3d r =
          rel * Eigen::Vector3d((p[0] - k.cx) / (zoom * k.fx), (p[1] - k.cy) / (zoom * k.fy), 1);
      const double x = k.fx * r.x() / r.z() + k.cx, y = k.fy * r.y() / r.z() + k.cy;
      if (r.z() <= 0 || x < -1e-9 || x > k.width + 1e-9 || y < -1e-9 || y > k.height + 1e-9) {
        return false;
      }
    }
  }
  return true;
}

TEST(CropNeeded, MatchesTheGeometryOfAYawOffset) {
  const Intrinsics k = camera();
  const Quat real = rotation_exp({0.0, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(frame_crop_needed(real, real, k), 1.0);
  const double theta = 2.0 / kDeg;
  const Quat virt = rotation_exp({0.0, theta, 0.0});
  const double z = frame_crop_needed(real, virt, k);
  // Centre row alone: tan(atan(W/2zf) + θ) = W/2f; the corners need a little more.
  const double half = 320.0 / 500.0;
  const double z_row = half / std::tan(std::atan(half) - theta);
  EXPECT_GE(z, z_row - 1e-4);
  EXPECT_LT(z, 1.1 * z_row);
  EXPECT_TRUE(fits_densely(real, virt, k, z + 2e-4));
  EXPECT_FALSE(fits_densely(real, virt, k, z - 2e-3));
}

TEST(CropNeeded, RollNeedsCropAndTheWholePathTakesTheWorstFrame) {
  const Intrinsics k = camera();
  const Quat real = rotation_exp({0.0, 0.0, 0.0});
  const Quat roll = rotation_exp({0.0, 0.0, 3.0 / kDeg});
  const double z_roll = frame_crop_needed(real, roll, k);
  EXPECT_GT(z_roll, 1.05);
  EXPECT_TRUE(fits_densely(real, roll, k, z_roll + 2e-4));
  EXPECT_FALSE(fits_densely(real, roll, k, z_roll - 2e-3));
  const CropNeed c = crop_needed({real, real, real}, {real, roll, real}, k);
  EXPECT_DOUBLE_EQ(c.max_zoom, z_roll);
  EXPECT_NEAR(c.fov_kept, 1.0 / z_roll, 1e-12);
  EXPECT_NEAR(c.max_deviation_deg, 3.0, 1e-9);
  EXPECT_THROW(crop_needed({real}, {real, real}, k), std::invalid_argument);
  // Past the limit: reported as the limit.
  EXPECT_DOUBLE_EQ(frame_crop_needed(real, rotation_exp({0.0, 1.2, 0.0}), k, 2.0), 2.0);
}

// The frame-to-frame residual against a truth: one 2-degree step the path misses in four pairs
// is sqrt(2^2 / 4) = 1 deg/frame; a constant offset from the truth costs nothing.
TEST(StepResidual, RmsOverFramePairsOfTheMissedSteps) {
  const Quat still = Quat::identity();
  const Quat turned = rotation_exp({0.0, 2.0 * M_PI / 180.0, 0.0});
  const std::vector<Quat> truth{still, still, turned, turned, turned};
  EXPECT_NEAR(step_residual_rms_deg(std::vector<Quat>(5, still), truth), 1.0, 1e-9);
  const Quat offset = rotation_exp({0.1, 0.0, 0.0});
  std::vector<Quat> shifted;
  for (const Quat& t : truth) {
    shifted.push_back(t * offset);
  }
  EXPECT_NEAR(step_residual_rms_deg(shifted, truth), 0.0, 1e-6);
  EXPECT_THROW(step_residual_rms_deg({still}, {still}), std::invalid_argument);
  EXPECT_THROW(step_residual_rms_deg({still, still}, truth), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::core::smoothing
