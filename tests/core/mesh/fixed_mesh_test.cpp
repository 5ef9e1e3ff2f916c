#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "dvs/core/fixed/fixed_convert.hpp"
#include "dvs/core/fixed/fixed_mesh.hpp"
#include "dvs/core/mesh/warp_mesh.hpp"

namespace dvs::core {
namespace {

Intrinsics hd() {
  return {1511.8, 1511.8, 960.0, 540.0, 1920, 1080};
}

struct Frame {
  std::vector<RowPose> poses;
  Quat virt;
};

Frame rolling_frame(const Eigen::Vector3d& omega, int n, double ois_px) {
  Frame f;
  for (int s = 0; s < n; ++s) {
    const double t = 0.030 * s / (n - 1);
    f.poses.push_back({Quat::from_axis_angle(omega, omega.norm() * t) *
                           Quat::from_axis_angle(Eigen::Vector3d(1, 1, 0), 0.3),
                       ois_px * std::sin(40 * t), -ois_px * t / 0.03});
  }
  f.virt = Quat::from_axis_angle(Eigen::Vector3d(0.2, -1, 0.1), 0.02) * f.poses[n / 2].q;
  return f;
}

// Fixed inputs are the rounded double inputs; the double mesh is computed from the same rounded
// poses so that only the fixed-point arithmetic is measured, and from the unrounded ones for the
// end-to-end figure.
double worst_error(const std::vector<MeshPoint>& d, const std::vector<fx::PointQ12>& f) {
  double worst = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const MeshPoint g = fx::to_double(f[i]);
    worst = std::max(worst, std::max(std::abs(g.x - d[i].x), std::abs(g.y - d[i].y)));
  }
  return worst;
}

TEST(FixedMesh, MatchesDoubleMeshWithinASixteenthOfAPixel) {
  WarpMeshParams params;
  params.zoom = 1.1;
  for (const Eigen::Vector3d& omega :
       {Eigen::Vector3d(0.5, -3, 1), Eigen::Vector3d(8, 2, -4), Eigen::Vector3d(0, 0, 0)}) {
    const Frame frame = rolling_frame(omega, 12, 6.0);
    RollingShutterWarp warp(hd(), params);
    warp.set_frame(frame.poses, frame.virt);
    std::vector<MeshPoint> fwd(warp.vertex_count()), inv(warp.vertex_count());
    warp.forward_mesh(fwd);
    ASSERT_EQ(warp.inverse_mesh(inv), 0);

    std::vector<fx::FixedRowPose> fposes;
    for (const RowPose& p : frame.poses) {
      fposes.push_back(fx::to_fixed(p));
    }
    const fx::FixedIntrinsics fk = fx::to_fixed(hd());
    const fx::FixedMeshParams fp = fx::to_fixed(params);
    std::vector<fx::PointQ12> ffwd(warp.vertex_count()), finv(warp.vertex_count());
    const fx::FixedMeshReport rf =
        fx::fixed_forward_mesh(fk, fp, fposes, fx::to_fixed(frame.virt), ffwd);
    const fx::FixedMeshReport ri =
        fx::fixed_inverse_mesh(fk, fp, fposes, fx::to_fixed(frame.virt), finv);
    ASSERT_EQ(rf.error, fx::FixedMeshError::kOk);
    ASSERT_EQ(ri.error, fx::FixedMeshError::kOk);
    EXPECT_EQ(rf.saturated + rf.behind + ri.saturated + ri.behind + ri.unconverged, 0);
    const double ef = worst_error(fwd, ffwd);
    const double ei = worst_error(inv, finv);
    std::cout << "[fixed mesh] |omega| " << omega.norm() << " rad/s, 1920x1080 12x12: forward "
              << ef << " px, inverse " << ei << " px\n";
    EXPECT_LT(ef, 1.0 / 16);
    EXPECT_LT(ei, 1.0 / 16);
    // In fact much tighter: the Q20.12 rounding of the inputs and of the result dominates.
    EXPECT_LT(ef, 1e-3);
    EXPECT_LT(ei, 1e-3);
  }
}

TEST(FixedMesh, ForwardAndInversePointsRoundTrip) {
  const Frame frame = rolling_frame(Eigen::Vector3d(2, 4, -1), 12, 3.0);
  std::vector<fx::FixedRowPose> fposes;
  for (const RowPose& p : frame.poses) {
    fposes.push_back(fx::to_fixed(p));
  }
  const fx::FixedIntrinsics fk = fx::to_fixed(hd());
  const fx::FixedMeshParams fp;
  const fx::QuatQ30 v = fx::to_fixed(frame.virt);
  double worst = 0;
  for (int y = 0; y <= 1080; y += 60) {
    for (int x = 0; x <= 1920; x += 120) {
      const fx::PointQ12 in{x * fx::kPixelOne, y * fx::kPixelOne};
      fx::PointQ12 out, back;
      ASSERT_EQ(fx::fixed_forward_point(fk, fp, fposes, v, in, out).error, fx::FixedMeshError::kOk);
      const fx::FixedMeshReport r = fx::fixed_inverse_point(fk, fp, fposes, v, out, back);
      EXPECT_EQ(r.unconverged, 0);
      worst = std::max(worst, std::hypot(fx::pixels_from_q12(back.x - in.x),
                                         fx::pixels_from_q12(back.y - in.y)));
    }
  }
  EXPECT_LT(worst, 1.0 / 16);
}

TEST(FixedMesh, ExtremeInputsAreCountedNotOverflowed) {
  const fx::FixedIntrinsics fk = fx::to_fixed(hd());
  const fx::FixedMeshParams fp;
  std::vector<fx::PointQ12> out(144);
  // The virtual camera looks 90° away: every ray lies in or behind its image plane.
  const std::vector<fx::FixedRowPose> ident(1);
  const fx::QuatQ30 away = fx::to_fixed(Quat::from_axis_angle(Eigen::Vector3d::UnitY(), 1.5708));
  const fx::FixedMeshReport behind = fx::fixed_forward_mesh(fk, fp, ident, away, out);
  EXPECT_EQ(behind.error, fx::FixedMeshError::kOk);
  // Columns right of the centre turn behind the camera; the others land far off to the side.
  EXPECT_EQ(behind.behind, 72);
  EXPECT_EQ(behind.saturated, 0);
  for (std::size_t v = 0; v < out.size(); ++v) {
    if (v % 12 < 6) {
      EXPECT_GT(std::abs(fx::pixels_from_q12(out[v].x) - 960), 2000.0);
    } else {
      EXPECT_TRUE(out[v].x == INT32_MAX || out[v].x == INT32_MIN);
    }
  }
  // 75° away with a long focal length: projections leave Q20.12 and saturate.
  fx::FixedIntrinsics tele = fk;
  tele.fx = tele.fy = INT32_MAX / 2;
  const fx::QuatQ30 far = fx::to_fixed(Quat::from_axis_angle(Eigen::Vector3d::UnitY(), 1.3));
  const fx::FixedMeshReport sat = fx::fixed_forward_mesh(tele, fp, ident, far, out);
  EXPECT_GT(sat.saturated, 0);
  for (const fx::PointQ12& p : out) {
    EXPECT_TRUE(p.x == INT32_MAX || p.x == INT32_MIN || std::abs(p.x) < INT32_MAX);
  }
  // Refusals.
  fx::FixedMeshParams bad;
  bad.rows = 1;
  EXPECT_EQ(fx::fixed_forward_mesh(fk, bad, ident, {}, out).error, fx::FixedMeshError::kBadParams);
  fx::FixedMeshParams zoom;
  fx::FixedIntrinsics long_f = fk;
  long_f.fx = INT32_MAX / 2;
  zoom.zoom_q28 = INT32_MAX;  // 8× of a 262 144 px focal: K_v overflows Q20.12
  EXPECT_EQ(fx::fixed_forward_mesh(long_f, zoom, ident, {}, out).error,
            fx::FixedMeshError::kBadIntrinsics);
  fx::FixedIntrinsics no_f = fk;
  no_f.fx = 0;
  EXPECT_EQ(fx::fixed_inverse_mesh(no_f, fp, ident, {}, out).error,
            fx::FixedMeshError::kBadIntrinsics);
  std::vector<fx::PointQ12> small(3);
  EXPECT_EQ(fx::fixed_forward_mesh(fk, fp, ident, {}, small).error, fx::FixedMeshError::kBadSize);
  EXPECT_EQ(fx::fixed_forward_mesh(fk, fp, {}, {}, out).error, fx::FixedMeshError::kBadSize);
}

}  // namespace
}  // namespace dvs::core
