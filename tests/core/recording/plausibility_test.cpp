#include "dvs/core/sensors/plausibility.hpp"
#include "dvs/core/lens/lens_plausibility.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>

#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/sensors/axis_map.hpp"

namespace dvs::core {
namespace {

// `f` throws ImplausibleValue whose message holds every needle.
void expect_refused(const std::function<void()>& f, std::initializer_list<std::string> needles) {
  try {
    f();
    ADD_FAILURE() << "accepted";
  } catch (const ImplausibleValue& e) {
    for (const std::string& n : needles) {
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " / " << n;
    }
  }
}

// The focal length at which a `width`-px frame spans `fov` degrees.
double focal_for(double fov, int width) {
  return 0.5 * width / std::tan(0.5 * fov * std::numbers::pi / 180.0);
}

TEST(Plausibility, FocalLengthAsAFieldOfViewOfTheVideo) {
  EXPECT_NEAR(horizontal_fov_deg(160.0, 320), 90.0, 1e-12);
  // The edges of 1..179 deg on a 320-px video, just inside and just outside.
  EXPECT_NO_THROW(check_focal_length(focal_for(1.0, 320) * (1 - 1e-9), 320, "f"));
  EXPECT_NO_THROW(check_focal_length(focal_for(179.0, 320) * (1 + 1e-9), 320, "f"));
  expect_refused([] { check_focal_length(focal_for(1.0, 320) * 1.001, 320, "--focal"); },
                 {"--focal", "320-px-wide", "1 to 179 deg"});
  expect_refused([] { check_focal_length(focal_for(179.0, 320) * 0.999, 320, "--focal"); },
                 {"--focal", "179"});
  // The cases: 1e6 and 1 px on 320 px; 1e-9; a NaN and a negative.
  for (const double f : {1e6, 1.0, 1e-9, std::nan(""), -5.0, 0.0}) {
    expect_refused([f] { check_focal_length(f, 320, "x"); }, {"x: a focal length of"});
  }
  // The same 1e6 px is a plausible telephoto on an 8K-wide video... no: 0.44 deg. 2e5 px is 2.2.
  EXPECT_NO_THROW(check_focal_length(2e5, 7680, "f"));
  EXPECT_NO_THROW(check_field_of_view(1.0, "v"));
  EXPECT_NO_THROW(check_field_of_view(179.0, "v"));
  expect_refused([] { check_field_of_view(179.01, "--camera-fov-deg"); },
                 {"--camera-fov-deg", "179.01"});
  expect_refused([] { check_field_of_view(0.9999, "v"); }, {"v:"});
  expect_refused([] { check_field_of_view(std::nan(""), "v"); }, {"v:"});
}

TEST(Plausibility, PrincipalPointInsideTheFrameAndSquarePixels) {
  const Intrinsics k{250, 250, 160, 90, 320, 180};
  EXPECT_NO_THROW(check_intrinsics(k, 320, 180, "k"));
  for (const auto& [cx, cy] : {std::pair{0.0, 0.0}, {320.0, 180.0}, {0.0, 180.0}}) {
    Intrinsics e = k;
    e.cx = cx;
    e.cy = cy;
    EXPECT_NO_THROW(check_intrinsics(e, 320, 180, "k"));  // the frame's edges are inside
  }
  for (const auto& [cx, cy] :
       {std::pair{-0.001, 90.0}, {320.001, 90.0}, {160.0, -1e300}, {1e300, 90.0}}) {
    Intrinsics e = k;
    e.cx = cx;
    e.cy = cy;
    expect_refused([&] { check_intrinsics(e, 320, 180, "c.calib.txt"); },
                   {"c.calib.txt", "principal point", "inside the 320x180 frame"});
  }
  Intrinsics squeezed = k;
  squeezed.fy = 2.0 * k.fx;
  EXPECT_NO_THROW(check_intrinsics(squeezed, 320, 180, "k"));
  squeezed.fy = 2.001 * k.fx;
  expect_refused([&] { check_intrinsics(squeezed, 320, 180, "k"); }, {"fy", "factor 2"});
  squeezed.fy = 0.499 * k.fx;
  expect_refused([&] { check_intrinsics(squeezed, 320, 180, "k"); }, {"fy"});
  Intrinsics tiny = k;
  tiny.fx = tiny.fy = 1e-9;
  expect_refused([&] { check_intrinsics(tiny, 320, 180, "k"); }, {"k fx", "1e-09"});
}

TEST(Plausibility, AspectOfACalibrationAgainstTheVideo) {
  const Intrinsics four_three{250, 250, 160, 120, 320, 240};
  expect_refused([&] { check_same_aspect(four_three, 1920, 1080, "c.calib.txt: intrinsics"); },
                 {"c.calib.txt", "320x240", "1920x1080", "anisotropically"});
  EXPECT_NO_THROW(check_same_aspect(four_three, 640, 480, "k"));
  // 1% either way passes (rounded sizes), just beyond does not.
  const Intrinsics wide{500, 500, 320, 180, 640, 360};
  EXPECT_NO_THROW(check_same_aspect(wide, 1616, 900, "k"));  // aspect 1.7956: +1.0%
  EXPECT_NO_THROW(check_same_aspect(wide, 1585, 900, "k"));  // 1.7611: -0.95%
  expect_refused([&] { check_same_aspect(wide, 1618, 900, "k"); }, {"aspect"});
  expect_refused([&] { check_same_aspect(wide, 1582, 900, "k"); }, {"aspect"});
}

TEST(Plausibility, ReadoutAtMostOneFramePeriod) {
  std::vector<FrameTiming> frames;
  for (int i = 0; i < 5; ++i) {
    frames.push_back({i * 33'333'333LL + (i == 3 ? 5'000'000 : 0), 0, 0});
  }
  EXPECT_EQ(median_frame_period(frames), 33'333'333);
  EXPECT_EQ(median_frame_period({frames[0]}), std::nullopt);
  EXPECT_NO_THROW(check_readout(33'333'333, 33'333'333, "r"));
  EXPECT_NO_THROW(check_readout(-33'333'333, 33'333'333, "r"));  // bottom to top
  expect_refused([] { check_readout(33'333'334, 33'333'333, "c.calib.txt: readout_ns"); },
                 {"c.calib.txt: readout_ns", "one frame period"});
  expect_refused([] { check_readout(500'000'000, 33'333'333, "c"); }, {"500 ms", "30 fps"});
  expect_refused([] { check_readout(-999'000'000, 33'333'333, "x.gcsv: frame_readout_time"); },
                 {"x.gcsv: frame_readout_time", "999 ms"});
}

TEST(Plausibility, GyroRatesWithinACamerasRange) {
  std::vector<GyroSample> g;
  for (int i = 0; i < 100; ++i) {
    g.push_back({i * 1'000'000LL, Eigen::Vector3d(0.3, -0.2, 0.1)});
  }
  EXPECT_EQ(check_gyro_rates(g, "log"), std::nullopt);
  g[40].omega = Eigen::Vector3d(kMaxGyroRateRadS, 0, 0);
  EXPECT_EQ(check_gyro_rates(g, "log"), std::nullopt);  // the range itself passes
  g[40].omega = Eigen::Vector3d(kMaxGyroRateRadS * 1.001, 0, 0);
  expect_refused([&] { check_gyro_rates(g, "x.gcsv"); },
                 {"x.gcsv: gyro sample 40", "4000 deg/s", "gscale"});
  g[40].omega = Eigen::Vector3d(std::nan(""), 0, 0);
  expect_refused([&] { check_gyro_rates(g, "x.gcsv"); }, {"gyro sample 40"});
  // deg/s read as rad/s: the median over 1 rad/s warns, at it does not.
  for (auto& s : g) {
    s.omega = Eigen::Vector3d(1.0, 0, 0);
  }
  EXPECT_EQ(check_gyro_rates(g, "log"), std::nullopt);
  for (auto& s : g) {
    s.omega = Eigen::Vector3d(1.001, 0, 0);
  }
  const auto w = check_gyro_rates(g, "x.gcsv");
  ASSERT_TRUE(w);
  EXPECT_NE(w->find("x.gcsv: the median gyro rate"), std::string::npos) << *w;
  EXPECT_NE(w->find("deg/s"), std::string::npos) << *w;
}

TEST(Plausibility, ProperRotationsOnly) {
  EXPECT_TRUE(is_proper_rotation(Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(is_proper_rotation(camera_map_from_orientation("yxz")));
  EXPECT_FALSE(is_proper_rotation(camera_map_from_orientation("yxZ")));
  EXPECT_FALSE(is_proper_rotation(-Eigen::Matrix3d::Identity()));
  EXPECT_FALSE(is_proper_rotation(2.0 * Eigen::Matrix3d::Identity()));
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(0, 0) = std::nan("");
  EXPECT_FALSE(is_proper_rotation(nan));
  EXPECT_TRUE(is_proper_rotation(
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix()));
}

TEST(Plausibility, LensMonotonicOverTheFrame) {
  const Intrinsics k{1820.5, 1818.9, 1915.2, 1082.6, 3840, 2160};
  const std::array<double, 4> d{0.052, -0.031, 0.012, -0.0021};
  EXPECT_NO_THROW(check_lens_over_frame(LensModel::fisheye(k, d), "lens.json"));
  // k1 = -5 folds near 15 deg, well inside the frame's corners (about 50 deg).
  expect_refused(
      [&] {
        check_lens_over_frame(LensModel::fisheye(k, {-5, -0.031, 0.012, 0}), "l");
      },
      {"l:", "stops growing", "farthest corner"});
  // k1 = 1e10 grows without folding, but squeezes the frame's width into 0.05 deg.
  expect_refused(
      [&] {
        check_lens_over_frame(LensModel::fisheye(k, {1e10, -0.031, 0.012, 0}), "l");
      },
      {"field through this lens", "at least 1 deg"});
  Intrinsics off = k;
  off.cx = -1e6;
  expect_refused([&] { check_lens_over_frame(LensModel::fisheye(off, d), "l"); },
                 {"principal point", "3840x2160"});
  Intrinsics tiny = k;
  tiny.fx = tiny.fy = 1e-9;
  expect_refused([&] { check_lens_over_frame(LensModel::fisheye(tiny, d), "l"); },
                 {"farthest corner"});
  // Just covered: a fold whose reach is the farthest corner passes a hair inside, not outside.
  // Radial-tangential r (1 + k1 r^2) with k1 < 0 folds at r = 1/sqrt(-3 k1), reaching
  // 2 / (3 sqrt(-3 k1)); the corner of a frame with f = w/2 = h/2 is at distorted radius sqrt(2),
  // reached exactly for k1 = -2/27.
  const Intrinsics unit{100, 100, 100, 100, 200, 200};
  const double k1_fold_at_corner = -2.0 / 27.0;
  EXPECT_NO_THROW(check_lens_over_frame(
      LensModel::radial_tangential(unit, {k1_fold_at_corner * 0.99, 0, 0, 0, 0}), "l"));
  expect_refused(
      [&] {
        check_lens_over_frame(
            LensModel::radial_tangential(unit, {k1_fold_at_corner * 1.01, 0, 0, 0, 0}), "l");
      },
      {"farthest corner"});
  // A pinhole profile: its focal length as a field of view.
  EXPECT_NO_THROW(check_lens_over_frame(LensModel::pinhole(unit), "l"));
  expect_refused(
      [&] {
        check_lens_over_frame(LensModel::pinhole({1e6, 1e6, 100, 100, 200, 200}), "l");
      },
      {"1 to 179 deg"});
}

}  // namespace
}  // namespace dvs::core
