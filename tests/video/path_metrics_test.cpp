#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "dvs/video/path_metrics.hpp"
#include "dvs/video/path_plot.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

using core::smoothing::PosePath;
using core::smoothing::rotation_exp;

// A slow sway (0.25 Hz yaw, 0.125 Hz roll: bins 2 and 1 of 8 s) is all low-frequency motion; 7 Hz
// roll shake of 1° on top of it moves the rotation series' energy out of the lowest bins while the
// translation series loses less of its own. (A linear pan would score only about 0.89: a ramp's
// spectrum falls as 1/k.)
TEST(PathStability, SlowPanScoresHighAndRollShakeLowersTheRotationPart) {
  PosePath pan, shaky;
  for (int k = 0; k < 240; ++k) {
    const core::TimeNs t = k * 33'333'333LL;
    const double s = t * 1e-9;
    const double deg = M_PI / 180.0;
    const core::Quat q = rotation_exp({0.0, 2.0 * deg * std::sin(2 * M_PI * 0.25 * s),
                                       0.5 * deg * std::sin(2 * M_PI * 0.125 * s)});
    pan.push_back(t, q);
    const double roll = 1.0 * deg * std::sin(2 * M_PI * 7.0 * s);
    shaky.push_back(t, rotation_exp({0.0, 0.0, roll}) * q);
  }
  const StabilityScore calm = path_stability(pan, 250.0, 320.0, 180.0);
  const StabilityScore shook = path_stability(shaky, 250.0, 320.0, 180.0);
  EXPECT_GT(calm.translation, 0.95);
  EXPECT_GT(calm.rotation, 0.95);
  EXPECT_LT(shook.rotation, 0.5) << "calm " << calm.rotation;
  EXPECT_GT(shook.translation, shook.rotation);
  EXPECT_NEAR(shook.combined, 0.5 * (shook.translation + shook.rotation), 1e-12);
  PosePath one;
  one.push_back(0, core::Quat{});
  EXPECT_THROW(path_stability(one, 250.0, 320.0, 180.0), std::invalid_argument);
  EXPECT_THROW(path_stability(pan, 0.0, 320.0, 180.0), std::invalid_argument);
}

TEST(PathResidual, ZeroForTheTruthAndMeasuresAddedShake) {
  PosePath truth, shaky;
  const double amp = 0.5 * M_PI / 180.0;  // 0.5 degrees at 7 Hz
  for (int k = 0; k < 300; ++k) {
    const core::TimeNs t = k * 33'333'333LL;
    const double s = t * 1e-9;
    const core::Quat q = rotation_exp({0.0, 0.2 * s, 0.0});
    truth.push_back(t, q);
    shaky.push_back(t, rotation_exp({amp * std::sin(2 * M_PI * 7.0 * s), 0, 0}) * q);
  }
  const PathResidual zero = path_residual(truth, truth);
  EXPECT_LT(zero.hf_rms_deg, 1e-9);
  EXPECT_LT(zero.rms_deg, 1e-9);
  PathResidualOptions o;
  o.focal_px = 1000.0;
  const PathResidual r = path_residual(shaky, truth, o);
  EXPECT_NEAR(r.hf_rms_deg, 0.5 / std::sqrt(2.0), 0.03);
  EXPECT_NEAR(r.hf_max_deg, 0.5, 0.05);
  EXPECT_NEAR(r.hf_rms_px, r.hf_rms_deg * M_PI / 180.0 * 1000.0, 1e-9);
  // A constant offset is not shake.
  PosePath offset;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    offset.push_back(truth.t_ns[k], rotation_exp({0.05, 0, 0}) * truth.q[k]);
  }
  EXPECT_LT(path_residual(offset, truth).hf_rms_deg, 1e-6);
}

TEST(PathPlot, DrawsThreePanelsWithALegend) {
  PosePath p;
  for (int k = 0; k < 50; ++k) {
    p.push_back(k * 20'000'000LL, rotation_exp({0.01 * k, -0.02 * k, 0.0}));
  }
  const auto s = path_series(p, core::Quat::identity(), 0, "real", {0, 0, 255});
  ASSERT_EQ(s.values.size(), 50u);
  EXPECT_NEAR(s.values[49].x(), 0.49 * 180.0 / M_PI, 1e-6 + 0.02 * 0.49 * 180.0 / M_PI);
  const cv::Mat img = plot_series({s}, "test", "deg", {800, 600});
  EXPECT_EQ(img.size(), cv::Size(800, 600));
  // Something red was drawn.
  cv::Mat red;
  cv::inRange(img, cv::Scalar(0, 0, 200), cv::Scalar(60, 60, 255), red);
  EXPECT_GT(cv::countNonZero(red), 200);
  EXPECT_THROW(plot_series({}, "x", "deg"), std::invalid_argument);
}

// A plot leaves as a lossless PNG under the output rules: it decodes to the drawn pixels, an
// existing file is kept without kYes, and a device is never written.
TEST(PathPlot, WritePlotPngKeepsThePixelsAndTheOutputRules) {
  PosePath p;
  for (int k = 0; k < 20; ++k) {
    p.t_ns.push_back(k * 100'000'000LL);
    p.q.push_back(rotation_exp(Eigen::Vector3d(0.0, 0.01 * k, 0.0)));
  }
  const cv::Mat img = plot_series({path_series(p, core::Quat::identity(), 0, "real", {0, 0, 255})},
                                  "t", "deg", {400, 300});
  const auto dir = testing::scratch("write_plot_png");
  const auto file = dir / "plot.png";
  write_plot_png(file, img, core::Overwrite::kRefuse);
  const cv::Mat back = cv::imread(file.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(back.size(), img.size());
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);
  EXPECT_THROW(write_plot_png(file, img, core::Overwrite::kRefuse), core::OutputRefused);
  write_plot_png(file, img, core::Overwrite::kYes);
  EXPECT_ANY_THROW(write_plot_png("/dev/null", img, core::Overwrite::kYes));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dvs::video
