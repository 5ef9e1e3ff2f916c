// Where a pixel's centre sits relative to the principal point, checked across the synthetic
// camera (dvs_synth), the core's rolling-shutter mesh and the MeshRenderer: all three must read
// pixel (x, y) at remap coordinate (x, y) with the log's cx, cy, or the stabilized frame shifts.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "dvs/core/mesh/warp_mesh.hpp"
#include "dvs/core/quaternion.hpp"
#include "dvs/video/mesh_render.hpp"
#include "dvs/video/synth/synth_clip.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

// The core mesh's vertices sit at x = W j / (cols - 1): read as remap coordinates, a homography
// grid of them must give exactly what warpPerspective gives for the same matrix.
TEST(PixelConvention, FrameEdgeGridMatchesWarpPerspective) {
  const cv::Size size(320, 180);
  const cv::Mat in = testing::textured_image(size, 7);
  const cv::Matx33d h(1.01, 0.02, 3.25, -0.015, 0.995, -2.5, 1e-5, 2e-5, 1.0);
  cv::Mat expected;
  cv::warpPerspective(in, expected, h, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT);
  RenderOptions o;
  MeshRenderer r(size, o);
  cv::Mat out;
  r.render(homography_grid(h, 33, 33, size, GridSpan::kFrameEdges), in, out);
  double worst = 0.0, mean_x = 0.0, mean_y = 0.0;
  int n = 0;
  for (int y = 0; y < size.height; y += 5) {
    for (int x = 0; x < size.width; x += 5) {
      const cv::Vec3d p = h * cv::Vec3d(x, y, 1.0);
      const cv::Vec2f m = r.dense_map().at<cv::Vec2f>(y, x);
      mean_x += m[0] - p[0] / p[2];
      mean_y += m[1] - p[1] / p[2];
      worst = std::max(worst, std::hypot(m[0] - p[0] / p[2], m[1] - p[1] / p[2]));
      ++n;
    }
  }
  EXPECT_LT(worst, 0.02);
  EXPECT_LT(std::abs(mean_x / n), 0.005);
  EXPECT_LT(std::abs(mean_y / n), 0.005);
  cv::Mat d;
  const cv::Rect inner(16, 16, size.width - 32, size.height - 32);
  cv::absdiff(out(inner), expected(inner), d);
  const cv::Scalar m = cv::mean(d);
  EXPECT_LT((m[0] + m[1] + m[2]) / 3.0, 0.6);
}

struct Offset {
  double mean_x = 0.0, mean_y = 0.0, worst = 0.0;
};

// Stabilizes frame k of a synthetic clip to its intended pose through the core mesh (true row
// poses, virtual camera K_v = diag(zoom f, zoom f, 1) about the log's cx, cy) and the
// MeshRenderer, and measures, per output pixel u, how far the scene point it shows lies from
// the one the ideal virtual camera sees at u: in output pixels.
Offset pipeline_offset(synth::SynthClip& clip, int k, double zoom, cv::Mat* rendered,
                       cv::Mat* ideal) {
  const core::Intrinsics& in = clip.intrinsics();
  const cv::Size size(in.width, in.height);
  core::WarpMeshParams mp;
  mp.rows = 12;
  mp.cols = 12;
  mp.zoom = zoom;
  core::RollingShutterWarp warp(in, mp);
  const auto& f = clip.log().frames[static_cast<std::size_t>(k)];
  std::vector<core::RowPose> rows(static_cast<std::size_t>(mp.rows));
  for (int s = 0; s < mp.rows; ++s) {
    const core::TimeNs t =
        f.t_start_ns +
        static_cast<core::TimeNs>(static_cast<double>(f.readout_ns) * s / (mp.rows - 1));
    const Eigen::Vector2d o = clip.ois_offset(t);
    rows[static_cast<std::size_t>(s)] = {clip.real_orientation(t), o.x(), o.y()};
  }
  const core::Quat virt = clip.intended_orientation(f.centre_ns());
  warp.set_frame(rows, virt);
  std::vector<core::MeshPoint> vertices(warp.vertex_count());
  EXPECT_EQ(warp.inverse_mesh(vertices), 0);
  WarpGrid grid;
  grid.cols = mp.cols;
  grid.rows = mp.rows;
  grid.frame = size;
  grid.span = GridSpan::kFrameEdges;
  for (const auto& v : vertices) {
    grid.x.push_back(static_cast<float>(v.x));
    grid.y.push_back(static_cast<float>(v.y));
  }
  MeshRenderer renderer(size);
  renderer.build_map(grid);

  // The ideal virtual camera: u -> scene pixel K_s R_v^T K_v^-1 u.
  const Eigen::Matrix3d rv = core::to_rotation_matrix(virt);
  const cv::Matx33d rvt(rv(0, 0), rv(1, 0), rv(2, 0), rv(0, 1), rv(1, 1), rv(2, 1), rv(0, 2),
                        rv(1, 2), rv(2, 2));
  const cv::Matx33d kv_inv(1.0 / (zoom * in.fx), 0, -in.cx / (zoom * in.fx), 0,
                           1.0 / (zoom * in.fy), -in.cy / (zoom * in.fy), 0, 0, 1);
  const cv::Matx33d ideal_h = clip.scene_camera() * rvt * kv_inv;
  // Scene pixels per output pixel near the centre.
  const double scale = clip.scene_camera()(0, 0) / (zoom * in.fx);
  Offset off;
  int n = 0;
  for (int y = 8; y < size.height - 8; y += 4) {
    for (int x = 8; x < size.width - 8; x += 4) {
      const cv::Vec2f p = renderer.dense_map().at<cv::Vec2f>(y, x);
      const synth::ScenePoint got = clip.trace(k, p[0], p[1]);
      const cv::Vec3d want = ideal_h * cv::Vec3d(x, y, 1.0);
      const double dx = (got.texel.x - want[0] / want[2]) / scale;
      const double dy = (got.texel.y - want[1] / want[2]) / scale;
      off.mean_x += dx;
      off.mean_y += dy;
      off.worst = std::max(off.worst, std::hypot(dx, dy));
      ++n;
    }
  }
  off.mean_x /= n;
  off.mean_y /= n;
  if (rendered != nullptr && ideal != nullptr) {
    cv::Mat frame;
    clip.render(k, frame);
    renderer.remap(frame, *rendered);
    cv::Mat map(size, CV_32FC2);
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        const cv::Vec3d s = ideal_h * cv::Vec3d(x, y, 1.0);
        map.at<cv::Vec2f>(y, x) = {static_cast<float>(s[0] / s[2]),
                                   static_cast<float>(s[1] / s[2])};
      }
    }
    cv::remap(testing::textured_image({800, 600}, 31), *ideal, map, cv::noArray(), cv::INTER_LINEAR,
              cv::BORDER_REFLECT_101);
  }
  return off;
}

// A 0.5 px disagreement anywhere (vertex grid read as pixel edges, principal point at (W-1)/2 in
// one place and W/2 in another) shifts the result by 0.25 px or more at zoom 2; the exact chain
// agrees to the mesh's interpolation error.
TEST(PixelConvention, SynthCameraCoreMeshAndRendererAgree) {
  const cv::Mat scene = testing::textured_image({800, 600}, 31);
  for (const bool ois : {false, true}) {
    synth::SynthOptions o;
    o.profile = "walking";
    o.seed = 3;
    o.width = 320;
    o.height = 180;
    o.fps = 15.0;
    o.duration_s = 1.0;
    o.sensor_margin_s = 0.2;
    o.ois = ois;
    synth::SynthClip clip(o, scene);
    for (const double zoom : {1.0, 2.0}) {
      const Offset off = pipeline_offset(clip, 6, zoom, nullptr, nullptr);
      std::printf(
          "pixel convention: ois %d zoom %.1f: mean offset (%+.4f, %+.4f) px, worst %.4f px\n",
          ois ? 1 : 0, zoom, off.mean_x, off.mean_y, off.worst);
      EXPECT_LT(std::abs(off.mean_x), 0.03) << "zoom " << zoom << " ois " << ois;
      EXPECT_LT(std::abs(off.mean_y), 0.03) << "zoom " << zoom << " ois " << ois;
      EXPECT_LT(off.worst, 0.15) << "zoom " << zoom << " ois " << ois;
    }
  }
}

// The same on the pixels: the stabilized frame against the ideal virtual view, by phase
// correlation of the two images.
TEST(PixelConvention, StabilizedFrameLinesUpWithTheIdealView) {
  synth::SynthOptions o;
  o.profile = "walking";
  o.seed = 3;
  o.width = 320;
  o.height = 180;
  o.fps = 15.0;
  o.duration_s = 1.0;
  o.sensor_margin_s = 0.2;
  synth::SynthClip clip(o, testing::textured_image({800, 600}, 31));
  cv::Mat rendered, ideal;
  pipeline_offset(clip, 6, 2.0, &rendered, &ideal);
  cv::Mat a, b;
  const cv::Rect inner(32, 26, 256, 128);
  cv::cvtColor(rendered(inner), a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(ideal(inner), b, cv::COLOR_BGR2GRAY);
  a.convertTo(a, CV_64F);
  b.convertTo(b, CV_64F);
  const cv::Point2d shift = cv::phaseCorrelate(b, a);
  std::printf(
      "pixel convention: stabilized vs ideal view, phase correlation shift (%+.4f, %+.4f) px\n",
      shift.x, shift.y);
  EXPECT_LT(std::abs(shift.x), 0.1);
  EXPECT_LT(std::abs(shift.y), 0.1);
}

}  // namespace
}  // namespace dvs::video
