// MeshRenderer::warp_rows, dvs's own bilinear plane warp: every compiled SIMD level against the
// plain per-pixel reference bit for bit (8 and 16 bits, borders in view, fast and slow lanes,
// tails of every length), and the reference against an exact bilinear evaluation in double
// precision that shares no code with it, within the bound its 1/128-pixel positions allow.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

#include "dvs/engine/simd/level.hpp"
#include "dvs/video/mesh_render.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

// A plane of `depth` with detail at every scale: smooth texture plus, at 16 bits, full-range
// noise (so the int32 blend is exercised at its largest values).
cv::Mat plane(cv::Size size, int depth, unsigned seed) {
  cv::Mat gray;
  const cv::Size drawn(std::max(size.width, 64), std::max(size.height, 64));
  cv::cvtColor(testing::textured_image(drawn, seed)(cv::Rect({0, 0}, size)), gray,
               cv::COLOR_BGR2GRAY);
  if (depth == CV_8U) {
    return gray;
  }
  cv::Mat deep(size, CV_16UC1);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> noise(0, 65535);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      deep.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(
          (y + x) % 7 == 0 ? noise(rng) : gray.at<std::uint8_t>(y, x) * 257);
    }
  }
  return deep;
}

// Output -> input homography: a turn by `angle` about the centre, a scale and a shift.
WarpGrid turned_grid(cv::Size size, double angle, double scale, double shift_x, double shift_y) {
  const double cx = size.width / 2.0, cy = size.height / 2.0;
  const double c = std::cos(angle) * scale, s = std::sin(angle) * scale;
  const cv::Matx33d h(c, -s, cx - c * cx + s * cy + shift_x, s, c, cy - s * cx - c * cy + shift_y,
                      1e-5, -2e-5, 1.0);
  return homography_grid(h, 12, 9, size, GridSpan::kFrameEdges);
}

struct Case {
  double angle, scale, shift_x, shift_y, zoom;
};
// Mild (every lane on the window path), strong turns (rows span more than two rows per 16
// lanes: gathers), borders in view on each side, and a zoom below 1 (extrapolated cells).
const Case kCases[] = {{0.01, 0.9, 3.25, -1.5, 1.0},  {0.01, 0.87, 0.0, 0.0, 1.15},
                       {0.2, 1.1, 7.25, -3.5, 1.0},   {-0.35, 0.8, -40.0, 25.0, 1.0},
                       {0.05, 1.3, 0.0, 0.0, 0.8},    {1.2, 0.5, 0.0, 0.0, 1.0},
                       {0.0, 1.0, -1000.0, 0.0, 1.0}, {0.0, 1.0, 0.3, 700.0, 1.0}};

// A case's render options at `depth`: its zoom, and a border value no texture sample hides.
RenderOptions options_for(const Case& c, int depth) {
  RenderOptions o;
  o.zoom = c.zoom;
  o.border_value = cv::Scalar::all(depth == CV_8U ? 16 : 4000);
  return o;
}

WarpGrid grid_for(const Case& c, cv::Size size) {
  return turned_grid(size, c.angle, c.scale, c.shift_x, c.shift_y);
}

cv::Mat warp_reference(const MeshRenderer& r, const WarpGrid& g, const cv::Mat& in) {
  cv::Mat out(r.dense_map().size(), in.type());
  r.warp_rows_reference(g, in, out, 0, out.rows);
  return out;
}

TEST(PlaneWarp, EveryLevelMatchesTheReferenceBitForBit) {
  for (const cv::Size size : {cv::Size(320, 180), cv::Size(202, 98), cv::Size(33, 17),
                              cv::Size(2, 2), cv::Size(1920, 64)}) {
    for (const int depth : {CV_8U, CV_16U}) {
      const cv::Mat in = plane(size, depth, 5);
      for (const Case& c : kCases) {
        MeshRenderer r(size, options_for(c, depth));
        const WarpGrid g = grid_for(c, size);
        r.prepare(g);
        const cv::Mat ref = warp_reference(r, g, in);
        for (const simd::Level level : simd::compiled_levels()) {
          if (!simd::cpu_supports(level)) {
            continue;
          }
          cv::Mat out(size, in.type(), cv::Scalar::all(1));
          // Two calls over split rows: a band is exactly its rows of the whole.
          r.warp_rows(g, in, out, 0, size.height / 2, level);
          r.warp_rows(g, in, out, size.height / 2, size.height, level);
          EXPECT_EQ(cv::norm(out, ref, cv::NORM_INF), 0.0)
              << simd::level_name(level) << " " << size << " depth " << depth << " angle "
              << c.angle << " scale " << c.scale << " zoom " << c.zoom;
        }
      }
    }
  }
}

// The exact value at (sx, sy): taps outside the plane read the border.
double exact_bilinear(const cv::Mat& in, double sx, double sy, double border, double* range) {
  const double fx = std::floor(sx), fy = std::floor(sy);
  const int x = static_cast<int>(fx), y = static_cast<int>(fy);
  auto at = [&](int xx, int yy) {
    if (xx < 0 || yy < 0 || xx >= in.cols || yy >= in.rows)
      return border;
    return in.depth() == CV_8U ? static_cast<double>(in.at<std::uint8_t>(yy, xx))
                               : static_cast<double>(in.at<std::uint16_t>(yy, xx));
  };
  const double p00 = at(x, y), p01 = at(x + 1, y), p10 = at(x, y + 1), p11 = at(x + 1, y + 1);
  *range = std::max({p00, p01, p10, p11}) - std::min({p00, p01, p10, p11});
  const double a = sx - fx, b = sy - fy;
  return (1 - b) * ((1 - a) * p00 + a * p01) + b * ((1 - a) * p10 + a * p11);
}

TEST(PlaneWarp, ReferenceIsTheExactBilinearWithinItsQuantization) {
  const cv::Size size(202, 98);
  for (const int depth : {CV_8U, CV_16U}) {
    const cv::Mat in = plane(size, depth, 7);
    for (const Case& c : kCases) {
      const RenderOptions o = options_for(c, depth);
      MeshRenderer r(size, o);
      const WarpGrid g = grid_for(c, size);
      r.build_map(g);  // the dense map: the same positions, computed by another path
      r.prepare(g);
      const cv::Mat out = warp_reference(r, g, in);
      for (int y = 0; y < size.height; ++y) {
        for (int x = 0; x < size.width; ++x) {
          const cv::Vec2f s = r.dense_map().at<cv::Vec2f>(y, x);
          double range = 0.0;
          const double want = exact_bilinear(in, s[0], s[1], o.border_value[0], &range);
          const double got =
              depth == CV_8U ? out.at<std::uint8_t>(y, x) : out.at<std::uint16_t>(y, x);
          // Rounding of the result (1/2) and of each position to 1/128 px (at most 1/256 px per
          // axis moves the value by range / 256 each).
          const double bound = 0.5 + range * (2.0 / 256.0) + 1e-9;
          ASSERT_LE(std::abs(got - want), bound)
              << "at (" << x << ", " << y << ") sampling (" << s[0] << ", " << s[1] << ")";
        }
      }
    }
  }
}

TEST(PlaneWarp, AgreesWithCvRemapOnTheSameMap) {
  // cv::remap quantizes positions to 1/32 px: both are bilinear on the same pixel convention,
  // so they differ by rounding only.
  const cv::Size size(320, 180);
  const cv::Mat in = plane(size, CV_8U, 9);
  for (const Case& c : kCases) {
    MeshRenderer r(size, {});
    const WarpGrid g = grid_for(c, size);
    r.build_map(g);
    cv::Mat theirs;
    r.remap(in, theirs);
    r.prepare(g);
    const cv::Mat ours = warp_reference(r, g, in);
    cv::Mat d;
    cv::absdiff(ours, theirs, d);
    // Each rounds its result (1/2) and its positions (1/64 and 1/256 px at most per axis):
    // 1 + 255 (2/64 + 2/256) < 10.
    EXPECT_LE(cv::norm(d, cv::NORM_INF), 10.0) << c.angle;
    EXPECT_LT(cv::mean(d)[0], 0.5) << c.angle;
  }
}

TEST(PlaneWarp, TinyPlanesReadOnlyTheirOwnSamples) {
  // Each plane is a view into a larger image whose other samples are the largest value: a tap
  // read past the plane's edge (instead of the border) changes the result. The output (32 x 24)
  // samples from one pixel before the plane to one past it, across every fast path.
  for (const int depth : {CV_8U, CV_16U}) {
    const double outside = depth == CV_8U ? 255 : 65535;
    for (int w = 1; w <= 6; ++w) {
      for (int h = 1; h <= 4; ++h) {
        cv::Mat canvas(64, 64, depth == CV_8U ? CV_8UC1 : CV_16UC1, cv::Scalar::all(outside));
        cv::Mat in = canvas(cv::Rect(0, 0, w, h));
        cv::randu(in, 0, outside / 2);
        const cv::Size out_size(32, 24);
        RenderOptions o;
        o.border_value = cv::Scalar::all(7);
        MeshRenderer r(out_size, o);
        const cv::Matx33d m((w + 2.0) / out_size.width, 0, -1.0, 0, (h + 2.0) / out_size.height,
                            -1.0, 0, 0, 1);
        const WarpGrid g = homography_grid(m, 5, 4, out_size, GridSpan::kFrameEdges);
        r.prepare(g);
        cv::Mat ref(out_size, in.type());
        r.warp_rows_reference(g, in, ref, 0, out_size.height);
        for (const simd::Level level : simd::compiled_levels()) {
          if (!simd::cpu_supports(level))
            continue;
          cv::Mat out(out_size, in.type());
          r.warp_rows(g, in, out, 0, out_size.height, level);
          EXPECT_EQ(cv::norm(out, ref, cv::NORM_INF), 0.0)
              << simd::level_name(level) << " " << w << "x" << h << " depth " << depth;
        }
        // The reference itself: no output exceeds the plane's and the border's values.
        double hi = 0;
        cv::minMaxLoc(ref, nullptr, &hi);
        EXPECT_LT(hi, outside / 2 + 1) << w << "x" << h;
      }
    }
  }
}

TEST(PlaneWarp, NonFiniteVerticesGiveTheBorder) {
  const cv::Size size(64, 32);
  const cv::Mat in = plane(size, CV_8U, 3);
  RenderOptions o;
  o.border_value = cv::Scalar::all(77);
  MeshRenderer r(size, o);
  WarpGrid g = identity_grid(4, 4, size, GridSpan::kFrameEdges);
  std::fill(g.x.begin(), g.x.end(), std::numeric_limits<float>::quiet_NaN());
  r.prepare(g);
  for (const simd::Level level : simd::compiled_levels()) {
    if (!simd::cpu_supports(level))
      continue;
    cv::Mat out(size, CV_8UC1, cv::Scalar::all(0));
    r.warp_rows(g, in, out, 0, size.height, level);
    EXPECT_EQ(cv::countNonZero(out != 77), 0) << simd::level_name(level);
  }
}

TEST(PlaneWarp, BadInputIsRefused) {
  const cv::Size size(64, 32);
  const WarpGrid g = identity_grid(4, 4, size, GridSpan::kFrameEdges);
  MeshRenderer r(size, {});
  cv::Mat out(size, CV_8UC1);
  const cv::Mat in(size, CV_8UC1, cv::Scalar::all(0));
  const simd::Level level = simd::best_level();
  EXPECT_THROW(r.warp_rows(g, in, out, 0, 32, level), std::invalid_argument);  // not prepared
  r.prepare(g);
  EXPECT_THROW(r.warp_rows(g, in, out, 0, 33, level), std::invalid_argument);
  EXPECT_THROW(r.warp_rows(g, in, out, 5, 4, level), std::invalid_argument);
  cv::Mat out16(size, CV_16UC1);
  EXPECT_THROW(r.warp_rows(g, in, out16, 0, 32, level), std::invalid_argument);
  cv::Mat small(16, 16, CV_8UC1);
  EXPECT_THROW(r.warp_rows(g, in, small, 0, 16, level), std::invalid_argument);
  const cv::Mat bgr(size, CV_8UC3);
  cv::Mat out3(size, CV_8UC3);
  EXPECT_THROW(r.warp_rows(g, bgr, out3, 0, 32, level), std::invalid_argument);
  RenderOptions nearest;
  nearest.interpolation = cv::INTER_NEAREST;
  MeshRenderer rn(size, nearest);
  rn.prepare(g);
  EXPECT_THROW(rn.warp_rows(g, in, out, 0, 32, level), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::video
