#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/mesh/warp_mesh.hpp"

namespace dvs::core {
namespace {

const Intrinsics kFrame{200.0, 200.0, 160.0, 90.0, 320, 180};

LensModel fisheye() {
  return LensModel::fisheye(kFrame, {0.06, -0.02, 0.01, -0.002});
}

WarpMeshParams params() {
  WarpMeshParams p;
  p.rows = 7;
  p.cols = 9;
  p.zoom = 1.1;
  return p;
}

// Row poses of a camera turning at a constant rate over the readout.
std::vector<RowPose> turning_rows(int n, const Quat& start, const Eigen::Vector3d& rate_per_frame) {
  std::vector<RowPose> rows;
  for (int s = 0; s < n; ++s) {
    const double u = n == 1 ? 0.0 : static_cast<double>(s) / (n - 1);
    const Quat d = Quat::from_axis_angle(rate_per_frame, rate_per_frame.norm() * u);
    rows.push_back({normalized(conjugate(d) * start), 0.0, 0.0});
  }
  return rows;
}

TEST(LensMesh, APinholeLensTakesTheHomographyPathBitForBit) {
  RollingShutterWarp plain(kFrame, params());
  RollingShutterWarp lens(LensModel::pinhole(kFrame), params(), LensOutput::kPinhole);
  EXPECT_FALSE(lens.uses_lens());
  const auto rows =
      turning_rows(7, Quat::from_axis_angle({0.1, 1, 0}, 0.03), Eigen::Vector3d(0.01, 0.02, 0.005));
  const Quat v = Quat::from_axis_angle({1, 0, 0.2}, -0.02);
  plain.set_frame(rows, v);
  lens.set_frame(rows, v);
  std::vector<MeshPoint> a(plain.vertex_count()), b(lens.vertex_count());
  plain.inverse_mesh(a);
  lens.inverse_mesh(b);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x, b[i].x);
    EXPECT_EQ(a[i].y, b[i].y);
  }
}

TEST(LensMesh, GlobalShutterFisheyeMeshIsUndistortRotateProjectPerVertex) {
  const LensModel lens = fisheye();
  RollingShutterWarp warp(lens, params(), LensOutput::kPinhole);
  EXPECT_TRUE(warp.uses_lens());
  const Quat real = Quat::from_axis_angle({0.2, 1, -0.3}, 0.05);
  const Quat virt = Quat::from_axis_angle({1, 0, 0.1}, -0.02);
  warp.set_frame(std::vector<RowPose>(7, RowPose{real, 0, 0}), virt);
  std::vector<MeshPoint> inv(warp.vertex_count());
  EXPECT_EQ(warp.inverse_mesh(inv), 0);
  const LensModel out = LensModel::pinhole(kFrame).zoomed(1.1);
  const Eigen::Matrix3d back = to_rotation_matrix(real * conjugate(virt));
  double worst = 0.0;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 9; ++j) {
      const MeshPoint o = warp.vertex(i, j);
      const Eigen::Vector3d ray = back * out.unproject({o.x, o.y}).ray;
      const Eigen::Vector2d expected = *lens.project(ray);
      const MeshPoint got = inv[static_cast<std::size_t>(i * 9 + j)];
      worst = std::max(worst, std::hypot(got.x - expected.x(), got.y - expected.y()));
    }
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(LensMesh, RollingShutterInverseAndForwardAgreeThroughTheLens) {
  for (LensOutput output : {LensOutput::kPinhole, LensOutput::kSameLens}) {
    RollingShutterWarp warp(fisheye(), params(), output);
    // 3 rad/s over a 20 ms readout.
    const auto rows =
        turning_rows(7, Quat::from_axis_angle({0, 1, 0}, 0.02), Eigen::Vector3d(0.02, 0.05, 0.01));
    warp.set_frame(rows, Quat::from_axis_angle({0.3, 1, 0}, 0.01));
    double worst = 0.0;
    int unconverged = 0;
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 9; ++j) {
        const MeshPoint o = warp.vertex(i, j);
        const InverseResult r = warp.inverse(o);
        unconverged += r.converged ? 0 : 1;
        const MeshPoint back = warp.forward(r.p);
        worst = std::max(worst, std::hypot(back.x - o.x, back.y - o.y));
      }
    }
    EXPECT_EQ(unconverged, 0) << to_string(output);
    EXPECT_LT(worst, 5e-3) << to_string(output);  // the row solve's 1e-3 px tolerance, amplified
  }
}

TEST(LensMesh, SameLensOutputWithoutMotionIsTheCropAlone) {
  RollingShutterWarp warp(fisheye(), params(), LensOutput::kSameLens);
  const Quat q = Quat::from_axis_angle({0.3, 1, 0}, 0.2);
  warp.set_frame(std::vector<RowPose>(7, RowPose{q, 0, 0}), q);
  // The output is the same fisheye at 1.1x focal: the centre stays, and a point at output
  // radius rho samples the input at the radius whose theta_d is rho/1.1.
  const InverseResult c = warp.inverse({kFrame.cx, kFrame.cy});
  EXPECT_NEAR(c.p.x, kFrame.cx, 1e-9);
  const InverseResult e = warp.inverse({kFrame.cx + 110.0, kFrame.cy});
  EXPECT_NEAR(e.p.x, kFrame.cx + 100.0, 1e-6);
  EXPECT_NEAR(e.p.y, kFrame.cy, 1e-9);
}

TEST(LensMesh, RaysTheLensCannotImageAreNotConvergedAndFarOutside) {
  // A lens that folds at 35 degrees, viewed by a virtual camera turned 40 degrees away.
  const LensModel lens = LensModel::fisheye(kFrame, {-2.0, 0, 0, 0});
  RollingShutterWarp warp(lens, params(), LensOutput::kPinhole);
  warp.set_frame(std::vector<RowPose>(1, RowPose{}), Quat::from_axis_angle({0, 1, 0}, 0.7));
  const InverseResult r = warp.inverse({kFrame.cx, kFrame.cy});
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(std::abs(r.p.x - kFrame.cx) > 3.0 * kFrame.width);
}

}  // namespace
}  // namespace dvs::core
