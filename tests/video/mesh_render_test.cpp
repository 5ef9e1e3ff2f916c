#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "dvs/video/mesh_render.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b, const cv::Rect& roi) {
  cv::Mat d;
  cv::absdiff(a(roi), b(roi), d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3.0;
}

TEST(MeshRenderer, IdentityMeshGivesTheIdenticalFrame) {
  const cv::Size size(320, 180);
  const cv::Mat in = testing::textured_image(size, 3);
  for (const bool fixed : {true, false}) {
    for (const GridSpan span : {GridSpan::kPixelCentres, GridSpan::kFrameEdges}) {
      RenderOptions o;
      o.fixed_point_map = fixed;
      MeshRenderer r(size, o);
      cv::Mat out;
      r.render(identity_grid(12, 12, size, span), in, out);
      EXPECT_EQ(cv::norm(in, out, cv::NORM_INF), 0.0) << "fixed " << fixed;
    }
  }
}

TEST(MeshRenderer, HomographyMeshMatchesWarpPerspective) {
  const cv::Size size(320, 180);
  const cv::Mat in = testing::textured_image(size, 5);
  // A mild rotation + perspective, output->input.
  const double a = 0.03;
  const cv::Matx33d h(std::cos(a) * 1.02, -std::sin(a), 6.0, std::sin(a), std::cos(a), -4.0, 2e-5,
                      -1e-5, 1.0);
  cv::Mat expected;
  cv::warpPerspective(in, expected, h, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT);
  RenderOptions o;
  o.fixed_point_map = false;
  MeshRenderer r(size, o);
  cv::Mat out;
  r.render(homography_grid(h, 33, 33, size), in, out);
  const cv::Rect inner(16, 16, size.width - 32, size.height - 32);
  // A 33x33 mesh of a mild homography is within a few hundredths of a pixel of it.
  EXPECT_LT(mean_abs_diff(out, expected, inner), 0.6);
  // The dense map itself, against the homography.
  double worst = 0.0;
  for (int y = 0; y < size.height; y += 7) {
    for (int x = 0; x < size.width; x += 7) {
      const cv::Vec3d p = h * cv::Vec3d(x, y, 1.0);
      const cv::Vec2f m = r.dense_map().at<cv::Vec2f>(y, x);
      worst = std::max(worst, std::hypot(m[0] - p[0] / p[2], m[1] - p[1] / p[2]));
    }
  }
  EXPECT_LT(worst, 0.02);
  // The fixed-point map renders the same to within its 1/32 px quantization.
  RenderOptions of;
  of.fixed_point_map = true;
  MeshRenderer rf(size, of);
  cv::Mat out_fixed;
  rf.render(homography_grid(h, 33, 33, size), in, out_fixed);
  EXPECT_LT(mean_abs_diff(out_fixed, out, inner), 0.5);
}

TEST(MeshRenderer, ZoomShowsTheCentralPartScaledUp) {
  const cv::Size size(320, 180);
  const cv::Mat in = testing::textured_image(size, 9);
  RenderOptions o;
  o.zoom = 2.0;
  o.fixed_point_map = false;
  MeshRenderer r(size, o);
  cv::Mat out;
  r.render(identity_grid(4, 4, size), in, out);
  // Output pixel p samples c + (p - c) / 2.
  const double cx = 0.5 * (size.width - 1), cy = 0.5 * (size.height - 1);
  for (const cv::Point p : {cv::Point(0, 0), cv::Point(319, 179), cv::Point(100, 40)}) {
    const cv::Vec2f m = r.dense_map().at<cv::Vec2f>(p);
    EXPECT_NEAR(m[0], cx + (p.x - cx) / 2.0, 1e-4);
    EXPECT_NEAR(m[1], cy + (p.y - cy) / 2.0, 1e-4);
  }
}

TEST(MeshRenderer, RejectsMismatchedGrids) {
  MeshRenderer r({64, 32});
  EXPECT_THROW(r.build_map(identity_grid(4, 4, {32, 32})), std::invalid_argument);
  WarpGrid g = identity_grid(4, 4, {64, 32});
  g.x.pop_back();
  EXPECT_THROW(r.build_map(g), std::invalid_argument);
  EXPECT_THROW(identity_grid(1, 4, {64, 32}), std::invalid_argument);
  RenderOptions bad;
  bad.zoom = 0.0;
  EXPECT_THROW(MeshRenderer({64, 32}, bad), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::video
