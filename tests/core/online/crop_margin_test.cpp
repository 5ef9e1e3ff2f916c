// The pinhole crop margin (crop_margin_angle(Intrinsics, zoom)) against the path metric's own
// crop measure (smoothing::frame_crop_needed, which samples the window's whole border): a virtual
// camera turned by the margin about any axis needs no more crop than the zoom gives, and a turn 2 %
// larger about some axis needs more.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/core/smoothing/baselines.hpp"
#include "dvs/core/smoothing/crop_limit.hpp"
#include "dvs/core/smoothing/path_quality.hpp"
#include "dvs/core/smoothing/pose_path.hpp"

namespace dvs::core {
namespace {

struct Frame {
  const char* name;
  Intrinsics k;
};

TEST(PinholeCropMargin, NoTurnWithinTheMarginNeedsMoreCropThanTheZoom) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  for (const Frame& f :
       {Frame{"1280x720 f600 (93 deg)", {600.0, 598.0, 642.0, 357.0, 1280, 720}},
        Frame{"640x360 phone f504", {504.0, 504.0, 320.0, 180.0, 640, 360}},
        Frame{"1920x1080 f1512", {1511.8, 1511.8, 960.0, 540.0, 1920, 1080}},
        Frame{"portrait 720x1280 f1000", {1000.0, 1000.0, 360.0, 640.0, 720, 1280}}}) {
    for (const double zoom : {1.05, 1.15, 1.3}) {
      const double margin = online::crop_margin_angle(f.k, zoom);
      ASSERT_GT(margin, 0.0);
      double worst = 1.0;  // the largest crop any turn by the margin needs
      for (int i = 0; i < 3000; ++i) {
        Eigen::Vector3d axis(gauss(rng), gauss(rng), gauss(rng));
        if (i < 6) {  // the six signed pure axes first
          axis = Eigen::Vector3d::Zero();
          axis[i / 2] = i % 2 == 0 ? 1.0 : -1.0;
        }
        const Quat turn = Quat::from_axis_angle(axis.normalized(), margin);
        worst = std::max(worst, smoothing::frame_crop_needed(Quat::identity(), turn, f.k, 4.0));
      }
      // Beyond the margin: 2 % more about some axis needs a larger crop.
      double beyond = 1.0;
      for (int i = 0; i < 3000; ++i) {
        const Eigen::Vector3d axis(gauss(rng), gauss(rng), gauss(rng));
        const Quat turn = Quat::from_axis_angle(axis.normalized(), 1.02 * margin);
        beyond = std::max(beyond, smoothing::frame_crop_needed(Quat::identity(), turn, f.k, 4.0));
      }
      // The old centre formula, atan(margin px / f), for the record: it allows more.
      const double centre = std::atan((1.0 - 1.0 / zoom) * 0.5 * std::min(f.k.width, f.k.height) /
                                      std::max(f.k.fx, f.k.fy));
      std::printf(
          "[crop margin] %s zoom %.2f: %.3f deg (centre formula %.3f); crop needed at it "
          "%.6f, at 1.02x %.5f\n",
          f.name, zoom, margin * 180 / M_PI, centre * 180 / M_PI, worst, beyond);
      // frame_crop_needed bisects the zoom to 1e-5.
      EXPECT_LE(worst, zoom + 2e-5) << f.name << " zoom " << zoom;
      EXPECT_GT(beyond, zoom + 2e-4) << f.name << " zoom " << zoom;
      EXPECT_LT(margin, centre) << f.name << " zoom " << zoom;
    }
  }
}

// The axis-aware limit against the same independent measure: for random real and virtual poses,
// fits() agrees with frame_crop_needed <= zoom, limit() keeps the turn's axis and stops where the
// window just fits, and a roll gets the room a roll has (more than the least angle).
TEST(CropLimit, PinholeWindowFitsExactlyWhereTheCropNeededIsTheZoom) {
  const Intrinsics k{504.0, 504.0, 320.0, 180.0, 640, 360};
  const double zoom = 1.15;
  const smoothing::CropLimit crop = smoothing::CropLimit::pinhole_window(k, zoom);
  ASSERT_TRUE(crop.active());
  EXPECT_DOUBLE_EQ(crop.least_angle(), online::crop_margin_angle(k, zoom));
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int agree = 0, limited = 0;
  for (int i = 0; i < 2000; ++i) {
    const Quat real = Quat::from_axis_angle(
        Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized(), unit(rng));
    const Eigen::Vector3d axis = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    const double angle = 2.5 * crop.least_angle() * unit(rng);
    const Quat virt = Quat::from_axis_angle(axis, angle) * real;
    const double need = smoothing::frame_crop_needed(real, virt, k);
    if (std::abs(need - zoom) > 1e-4) {  // away from the border, where both bisections agree
      EXPECT_EQ(crop.fits(virt, real), need <= zoom) << i;
      ++agree;
    }
    const Quat lim = crop.limit(virt, real);
    EXPECT_LE(smoothing::frame_crop_needed(real, lim, k), zoom + 2e-5) << i;
    if (!crop.fits(virt, real)) {
      ++limited;
      // Same axis, and maximal: 1 % further along it leaves the frame.
      const Eigen::Vector3d d = smoothing::rotation_log(lim * conjugate(real));
      EXPECT_GT(d.normalized().dot(axis), 1.0 - 1e-9) << i;
      const Quat further = Quat::from_axis_angle(axis, 1.01 * d.norm()) * real;
      EXPECT_GT(smoothing::frame_crop_needed(real, further, k), zoom) << i;
      EXPECT_GE(d.norm(), crop.least_angle() - 1e-12) << i;
    } else {
      EXPECT_LT(angle_between(lim, virt), 1e-15) << i;
    }
  }
  EXPECT_GT(agree, 1900);
  EXPECT_GT(limited, 300);
  // A roll of 1.5x the least angle fits; a pitch of 1.3x does not.
  const Quat r = Quat::identity();
  EXPECT_TRUE(
      crop.fits(Quat::from_axis_angle(Eigen::Vector3d::UnitZ(), 1.5 * crop.least_angle()), r));
  EXPECT_FALSE(
      crop.fits(Quat::from_axis_angle(Eigen::Vector3d::UnitX(), 1.3 * crop.least_angle()), r));
  // A fraction of the room: the turn scaled by 1 / fraction must fit.
  const Quat roll = Quat::from_axis_angle(Eigen::Vector3d::UnitZ(), 1.5 * crop.least_angle());
  const Quat roll_twice = Quat::from_axis_angle(Eigen::Vector3d::UnitZ(), 3.0 * crop.least_angle());
  EXPECT_EQ(crop.fits(roll, r, 0.5), crop.fits(roll_twice, r));
}

// Plane geometry, not dvs code: a roll θ about the optical axis (principal point centred) turns
// the window's corner (A, B) = (W, H) / 2zoom to height A sin θ + B cos θ, which meets the frame's
// edge H/2 at θ = asin(H / 2R) − atan2(B, A), R = |(A, B)| (the sideways bound never binds at
// 16:9); the focal length plays no part. A pitch moves the centre column's edge by the edge angle
// atan(H / 2f) − atan(H / 2zf), so no pitch room exceeds it.
TEST(CropLimit, RollAndPitchRoomMatchTheirClosedForms) {
  for (const double f : {504.0, 900.0}) {
    const Intrinsics k{f, f, 320.0, 180.0, 640, 360};
    for (const double zoom : {1.1, 1.15, 1.3}) {
      const smoothing::CropLimit crop = smoothing::CropLimit::pinhole_window(k, zoom);
      const double a = 320.0 / zoom, b = 180.0 / zoom;
      const double roll = std::asin(180.0 / std::hypot(a, b)) - std::atan2(b, a);
      const Quat r = Quat::identity();
      for (const double sign : {1.0, -1.0}) {
        const Eigen::Vector3d z(0.0, 0.0, sign);
        EXPECT_TRUE(crop.fits(Quat::from_axis_angle(z, 0.999 * roll), r)) << f << " " << zoom;
        EXPECT_FALSE(crop.fits(Quat::from_axis_angle(z, 1.001 * roll), r)) << f << " " << zoom;
      }
      const double edge = std::atan(180.0 / f) - std::atan(180.0 / (zoom * f));
      EXPECT_FALSE(crop.fits(Quat::from_axis_angle(Eigen::Vector3d::UnitX(), 1.001 * edge), r));
      EXPECT_LE(crop.least_angle(), edge);
      EXPECT_GT(roll, crop.least_angle());  // a roll has more room than the worst axis
    }
  }
}

TEST(CropLimit, ConeIsLimitDeviationAndNoneLimitsNothing) {
  const smoothing::CropLimit cone = smoothing::CropLimit::cone(0.03);
  const Quat real = Quat::from_axis_angle(Eigen::Vector3d(0.2, -0.5, 0.8).normalized(), 0.4);
  const Quat virt = Quat::from_axis_angle(Eigen::Vector3d(1, 2, -0.5).normalized(), 0.05) * real;
  EXPECT_LT(angle_between(cone.limit(virt, real), smoothing::limit_deviation(virt, real, 0.03)),
            1e-15);
  EXPECT_FALSE(cone.fits(virt, real));
  EXPECT_TRUE(cone.fits(virt, real, 1.0) == (angle_between(virt, real) <= 0.03));
  const smoothing::CropLimit none;
  EXPECT_FALSE(none.active());
  EXPECT_LT(angle_between(none.limit(virt, real), virt), 1e-15);
  EXPECT_FALSE(
      smoothing::CropLimit::pinhole_window({504.0, 504.0, 320.0, 180.0, 640, 360}, 1.0).active());
}

TEST(PinholeCropMargin, NoCropNoMargin) {
  const Intrinsics k{504.0, 504.0, 320.0, 180.0, 640, 360};
  EXPECT_EQ(online::crop_margin_angle(k, 1.0), 0.0);
  EXPECT_EQ(online::crop_margin_angle(k, 0.9), 0.0);
  EXPECT_LT(online::crop_margin_angle(k, 1.1), online::crop_margin_angle(k, 1.2));
}

}  // namespace
}  // namespace dvs::core
