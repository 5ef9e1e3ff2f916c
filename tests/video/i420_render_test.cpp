// I420Renderer: the banded render (each band's map built and used at once, bands over threads)
// against its plain reference (whole-frame maps, then cv::remap per plane), bit for bit at 8 and
// 16 bits, with the crop, a border in view and one or more threads. The reference is the render
// dvs_run used before, which the pixel-convention tests pin to the world.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "dvs/video/i420_render.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

cv::Mat i420_frame(cv::Size size, unsigned seed, bool deep) {
  cv::Mat i420;
  cv::cvtColor(testing::textured_image(size, seed), i420, cv::COLOR_BGR2YUV_I420);
  if (deep)
    i420.convertTo(i420, CV_16U, 4.0);
  return i420;
}

WarpGrid shaken_grid(cv::Size size, double angle, double scale) {
  const double cx = size.width / 2.0, cy = size.height / 2.0;
  const double c = std::cos(angle) * scale, s = std::sin(angle) * scale;
  const cv::Matx33d h(c, -s, cx - c * cx + s * cy + 7.25, s, c, cy - s * cx - c * cy - 3.5, 2e-5,
                      -1e-5, 1.0);
  return homography_grid(h, 12, 12, size, GridSpan::kFrameEdges);
}

struct ThreadsGuard {
  int saved = cv::getNumThreads();
  ~ThreadsGuard() { cv::setNumThreads(saved); }
};

TEST(I420Renderer, BandedRenderMatchesTheReferenceBitForBit) {
  ThreadsGuard guard;
  RenderOptions luma, chroma;
  luma.border_value = cv::Scalar::all(16);
  chroma.border_value = cv::Scalar::all(128);
  for (const cv::Size size : {cv::Size(320, 180), cv::Size(1920, 1080), cv::Size(202, 98)}) {
    for (const bool deep : {false, true}) {
      for (const int threads : {1, 2, 4}) {
        cv::setNumThreads(threads);
        I420Renderer r(size, luma, chroma);
        const cv::Mat in = i420_frame(size, 3, deep);
        // A mild shake inside the frame, then one that shows the border.
        for (const double angle : {0.01, 0.2}) {
          const WarpGrid g = shaken_grid(size, angle, angle > 0.1 ? 1.1 : 0.9);
          cv::Mat fast, ref;
          r.render(g, in, fast);
          r.render_reference(g, in, ref);
          ASSERT_EQ(fast.size(), in.size());
          ASSERT_EQ(fast.type(), in.type());
          EXPECT_EQ(cv::norm(fast, ref, cv::NORM_INF), 0.0)
              << size << (deep ? " 16-bit" : " 8-bit") << ", " << threads << " threads, angle "
              << angle;
        }
      }
    }
  }
}

TEST(I420Renderer, IdentityMeshGivesTheSameFrame) {
  const cv::Size size(320, 180);
  I420Renderer r(size, {}, {});
  const cv::Mat in = i420_frame(size, 4, false);
  cv::Mat out;
  r.render(identity_grid(12, 12, size, GridSpan::kFrameEdges), in, out);
  cv::Mat d;
  cv::absdiff(in, out, d);
  EXPECT_LE(cv::norm(d, cv::NORM_INF), 1.0);  // vertices at frame edges: sub-pixel rounding only
  EXPECT_LT(cv::mean(d)[0], 0.05);
}

TEST(I420Renderer, BadInputIsRefused) {
  EXPECT_THROW(I420Renderer({321, 180}, {}, {}), std::invalid_argument);
  RenderOptions fixed;
  fixed.fixed_point_map = true;
  EXPECT_THROW(I420Renderer({320, 180}, fixed, {}), std::invalid_argument);
  I420Renderer r({320, 180}, {}, {});
  cv::Mat out;
  const WarpGrid g = identity_grid(12, 12, {320, 180}, GridSpan::kFrameEdges);
  EXPECT_THROW(r.render(g, cv::Mat(180, 320, CV_8UC1), out), std::invalid_argument);
  EXPECT_THROW(r.render(g, cv::Mat(270, 320, CV_8UC3), out), std::invalid_argument);
  EXPECT_THROW(r.render(identity_grid(12, 12, {160, 90}), cv::Mat(270, 320, CV_8UC1), out),
               std::invalid_argument);
}

}  // namespace
}  // namespace dvs::video
