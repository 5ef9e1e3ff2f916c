// I420Renderer: the banded render (bands over threads) against its reference, bit for bit at 8
// and 16 bits, at every SIMD level, with a border in view and one or more threads: the plane
// warp's plain reference applied plane by plane where the level has a vector plane warp, and
// whole-frame maps + cv::remap where it bands cv::remap; and the two references against each
// other up to the rounding of positions.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "dvs/engine/simd/level.hpp"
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

// Plane by plane through the warp's plain reference: luma through the grid, chroma through the
// grid with its vertices halved.
cv::Mat render_plane_by_plane(cv::Size size, const RenderOptions& luma, const RenderOptions& chroma,
                              const WarpGrid& g, const cv::Mat& in) {
  const cv::Size half(size.width / 2, size.height / 2);
  WarpGrid gc = g;
  gc.frame = half;
  for (float& v : gc.x)
    v *= 0.5f;
  for (float& v : gc.y)
    v *= 0.5f;
  MeshRenderer ry(size, luma), rc(half, chroma);
  ry.prepare(g);
  rc.prepare(gc);
  cv::Mat out(in.size(), in.type());
  const int luma_rows = size.height, chroma_rows = half.height;
  const std::size_t es = in.elemSize1();
  auto view = [&](const cv::Mat& m, std::size_t offset, cv::Size s) {
    return cv::Mat(s, in.depth() == CV_16U ? CV_16UC1 : CV_8UC1,
                   const_cast<uchar*>(m.data) + offset * es, s.width * es);
  };
  const std::size_t u_at = static_cast<std::size_t>(size.area());
  const std::size_t v_at = u_at + static_cast<std::size_t>(half.area());
  cv::Mat oy = view(out, 0, size), ou = view(out, u_at, half), ov = view(out, v_at, half);
  ry.warp_rows_reference(g, view(in, 0, size), oy, 0, luma_rows);
  rc.warp_rows_reference(gc, view(in, u_at, half), ou, 0, chroma_rows);
  rc.warp_rows_reference(gc, view(in, v_at, half), ov, 0, chroma_rows);
  return out;
}

TEST(I420Renderer, BandedRenderMatchesItsReferenceBitForBit) {
  ThreadsGuard guard;
  RenderOptions luma, chroma;
  luma.border_value = cv::Scalar::all(16);
  chroma.border_value = cv::Scalar::all(128);
  for (const cv::Size size : {cv::Size(320, 180), cv::Size(1920, 1080), cv::Size(202, 98)}) {
    for (const bool deep : {false, true}) {
      const cv::Mat in = i420_frame(size, 3, deep);
      // A mild shake inside the frame, then one that shows the border.
      for (const double angle : {0.01, 0.2}) {
        const WarpGrid g = shaken_grid(size, angle, angle > 0.1 ? 1.1 : 0.9);
        const cv::Mat ref = render_plane_by_plane(size, luma, chroma, g, in);
        for (const simd::Level level : simd::compiled_levels()) {
          if (!simd::cpu_supports(level))
            continue;
          for (const int threads : {1, 2, 4}) {
            cv::setNumThreads(threads);
            I420Renderer r(size, luma, chroma, level);
            cv::Mat fast, remapped;
            r.render(g, in, fast);
            ASSERT_EQ(fast.size(), in.size());
            ASSERT_EQ(fast.type(), in.type());
            // Levels without a vector plane warp band cv::remap instead.
            if (!plane_warp_is_vectorized(level))
              r.render_reference(g, in, remapped);
            EXPECT_EQ(
                cv::norm(fast, plane_warp_is_vectorized(level) ? ref : remapped, cv::NORM_INF), 0.0)
                << size << (deep ? " 16-bit" : " 8-bit") << ", " << simd::level_name(level) << ", "
                << threads << " threads, angle " << angle;
          }
        }
      }
    }
  }
}

TEST(I420Renderer, RenderIsCvRemapsUpToPositionRounding) {
  // render_reference is cv::remap on dense maps (the render dvs_run used before, which the
  // pixel-convention tests pin to the world); it rounds positions to 1/32 px, render to 1/128.
  RenderOptions luma, chroma;
  luma.border_value = cv::Scalar::all(16);
  chroma.border_value = cv::Scalar::all(128);
  const cv::Size size(320, 180);
  I420Renderer r(size, luma, chroma);
  const cv::Mat in = i420_frame(size, 3, false);
  for (const double angle : {0.01, 0.2}) {
    const WarpGrid g = shaken_grid(size, angle, angle > 0.1 ? 1.1 : 0.9);
    cv::Mat ours, theirs, d;
    r.render(g, in, ours);
    r.render_reference(g, in, theirs);
    cv::absdiff(ours, theirs, d);
    EXPECT_LE(cv::norm(d, cv::NORM_INF), 10.0) << angle;  // as in plane_warp_test
    EXPECT_LT(cv::mean(d)[0], 0.5) << angle;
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

// Plane views with their own row steps (a decoder's frame where it lies: padded lines) render
// to the bits of the continuous frame they hold, at every level.
TEST(I420Renderer, StridedPlanesRenderLikeTheContinuousFrame) {
  RenderOptions luma, chroma;
  luma.border_value = cv::Scalar::all(16);
  chroma.border_value = cv::Scalar::all(128);
  const cv::Size size(202, 98);
  for (const bool deep : {false, true}) {
    const cv::Mat in = i420_frame(size, 5, deep);
    const I420Planes whole = i420_planes_of(in, size);
    // Each plane copied into a wider buffer, 40 samples of padding per line.
    cv::Mat pad_y(size.height, size.width + 40, whole.y.type(), cv::Scalar::all(255));
    cv::Mat pad_u(size.height / 2, size.width / 2 + 40, whole.y.type(), cv::Scalar::all(255));
    cv::Mat pad_v = pad_u.clone();
    I420Planes strided;
    strided.y = pad_y.colRange(0, size.width);
    strided.u = pad_u.colRange(0, size.width / 2);
    strided.v = pad_v.colRange(0, size.width / 2);
    whole.y.copyTo(strided.y);
    whole.u.copyTo(strided.u);
    whole.v.copyTo(strided.v);
    const WarpGrid g = shaken_grid(size, 0.2, 1.1);
    for (const simd::Level level : simd::compiled_levels()) {
      if (!simd::cpu_supports(level))
        continue;
      I420Renderer r(size, luma, chroma, level);
      cv::Mat from_mat, from_planes;
      r.render(g, in, from_mat);
      r.render(g, strided, from_planes);
      EXPECT_EQ(cv::norm(from_mat, from_planes, cv::NORM_INF), 0.0)
          << (deep ? "16-bit, " : "8-bit, ") << simd::level_name(level);
    }
  }
}

TEST(I420Renderer, BadInputIsRefused) {
  EXPECT_THROW(I420Renderer({321, 180}, {}, {}), std::invalid_argument);
  RenderOptions fixed;
  fixed.fixed_point_map = true;
  EXPECT_THROW(I420Renderer({320, 180}, fixed, {}), std::invalid_argument);
  RenderOptions reflect;
  reflect.border_mode = cv::BORDER_REFLECT;
  EXPECT_THROW(I420Renderer({320, 180}, {}, reflect), std::invalid_argument);
  I420Renderer r({320, 180}, {}, {});
  cv::Mat out;
  const WarpGrid g = identity_grid(12, 12, {320, 180}, GridSpan::kFrameEdges);
  EXPECT_THROW(r.render(g, cv::Mat(180, 320, CV_8UC1), out), std::invalid_argument);
  EXPECT_THROW(r.render(g, cv::Mat(270, 320, CV_8UC3), out), std::invalid_argument);
  EXPECT_THROW(r.render(identity_grid(12, 12, {160, 90}), cv::Mat(270, 320, CV_8UC1), out),
               std::invalid_argument);
  cv::Mat frame(270, 320, CV_8UC1, cv::Scalar(90));
  EXPECT_THROW(r.render(g, frame, frame), std::invalid_argument);  // in place
  I420Planes mixed = i420_planes_of(frame, {320, 180});
  mixed.u = cv::Mat(90, 160, CV_16UC1);
  EXPECT_THROW(r.render(g, mixed, out), std::invalid_argument);
  mixed = i420_planes_of(frame, {320, 180});
  mixed.v = cv::Mat(90, 150, CV_8UC1);
  EXPECT_THROW(r.render(g, mixed, out), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::video
