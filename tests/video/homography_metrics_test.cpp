#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dvs/video/frame_matcher.hpp"
#include "dvs/video/homography_metrics.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

cv::Matx33d similarity(double scale, double angle, double tx, double ty) {
  return {scale * std::cos(angle),
          -scale * std::sin(angle),
          tx,
          scale * std::sin(angle),
          scale * std::cos(angle),
          ty,
          0,
          0,
          1};
}

TEST(HomographyMetrics, DistortionIsTheSingularValueRatio) {
  // A rotation has no distortion (its eigenvalues are complex; singular values are both 1).
  EXPECT_NEAR(homography_distortion(similarity(1.3, 0.4, 10, -5)), 1.0, 1e-12);
  // diag(2, 1) then a rotation: singular values 2 and 1.
  const cv::Matx33d r = similarity(1.0, 0.7, 0, 0);
  const cv::Matx33d s(2, 0, 0, 0, 1, 0, 0, 0, 1);
  EXPECT_NEAR(homography_distortion(r * s), 0.5, 1e-12);
  // A shear [[1, k], [0, 1]]: singular values are the roots of s^2 - (2 + k^2) s + 1.
  const double k = 0.3;
  const double t = 2 + k * k;
  const double expected = std::sqrt((t - std::sqrt(t * t - 4)) / (t + std::sqrt(t * t - 4)));
  EXPECT_NEAR(homography_distortion({1, k, 0, 0, 1, 0, 0, 0, 1}), expected, 1e-12);
  // The overall scale of H does not matter.
  EXPECT_NEAR(homography_distortion(2.5 * (r * s)), 0.5, 1e-12);
}

TEST(HomographyMetrics, ScaleAndRotation) {
  EXPECT_NEAR(homography_scale(similarity(1.25, -0.2, 3, 4)), 1.25, 1e-12);
  EXPECT_NEAR(homography_rotation(similarity(1.25, -0.2, 3, 4)), -0.2, 1e-12);
  EXPECT_NEAR(homography_scale(3.0 * similarity(0.8, 0.1, 0, 0)), 0.8, 1e-12);
}

TEST(HomographyMetrics, LowFrequencyEnergyRatio) {
  const int n = 200;
  std::vector<double> slow(n), fast(n), mixed(n);
  for (int i = 0; i < n; ++i) {
    slow[i] = std::sin(2 * M_PI * 2.0 * i / n);   // bin 2
    fast[i] = std::sin(2 * M_PI * 40.0 * i / n);  // bin 40
    mixed[i] = slow[i] + fast[i];
  }
  EXPECT_NEAR(low_frequency_energy_ratio(slow), 1.0, 1e-9);
  EXPECT_NEAR(low_frequency_energy_ratio(fast), 0.0, 1e-9);
  EXPECT_NEAR(low_frequency_energy_ratio(mixed), 0.5, 1e-9);
  EXPECT_TRUE(std::isnan(low_frequency_energy_ratio({1, 2, 3})));
  EXPECT_EQ(low_frequency_energy_ratio(std::vector<double>(50, 3.0)), 1.0);
}

TEST(HomographyMetrics, StabilityRanksJitterBelowASmoothPan) {
  std::mt19937 rng(4);
  std::normal_distribution<double> jitter(0.0, 3.0);
  // Positions: one slow sweep, and a camera jittering in place; the pairs are the motions between
  // consecutive positions.
  std::vector<cv::Matx33d> smooth, shaky;
  cv::Matx33d prev_smooth = cv::Matx33d::eye(), prev_shaky = cv::Matx33d::eye();
  for (int k = 1; k <= 120; ++k) {
    const double u = std::sin(2 * M_PI * k / 120.0);
    const cv::Matx33d a = similarity(1.0, 0.02 * u, 20.0 * u, 5.0 * u);
    const cv::Matx33d b = similarity(1.0, 0.01 * jitter(rng), jitter(rng), jitter(rng));
    smooth.push_back(a * prev_smooth.inv());
    shaky.push_back(b * prev_shaky.inv());
    prev_smooth = a;
    prev_shaky = b;
  }
  const StabilityScore a = stability_from_pairs(smooth);
  const StabilityScore b = stability_from_pairs(shaky);
  EXPECT_GT(a.combined, 0.95);
  // White jitter spreads evenly: about 5 of 60 bins.
  EXPECT_LT(b.combined, 0.3);
  EXPECT_NEAR(b.combined, 0.5 * (b.translation + b.rotation), 1e-12);
}

TEST(FrameMatcher, RecoversAKnownHomographyAndRefusesUnrelatedImages) {
  const cv::Mat a = testing::textured_image({320, 180}, 31, 1);
  const cv::Matx33d h = similarity(1.05, 0.05, -6, 4);
  cv::Mat b;
  cv::warpPerspective(a, b, h, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  FrameMatcher m;
  const auto fit = m.fit(m.detect(a), m.detect(b));
  ASSERT_TRUE(fit.has_value());
  const cv::Matx33d g = fit->h * (1.0 / fit->h(2, 2));
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(g.val[i], h.val[i], i % 3 == 2 ? 0.5 : 0.01) << i;
  }
  EXPECT_NEAR(patch_correlation(a, b, fit->h), 1.0, 0.05);
  const cv::Mat c = testing::textured_image({320, 180}, 77, 1);
  EXPECT_FALSE(m.fit(m.detect(a), m.detect(c)).has_value());
  EXPECT_FALSE(m.fit(m.detect(cv::Mat(64, 64, CV_8U, cv::Scalar(9))), m.detect(a)).has_value());
}

}  // namespace
}  // namespace dvs::video
