#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "dvs/core/mesh/warp_mesh.hpp"

namespace dvs::core {
namespace {

Intrinsics hd() {
  return {1511.8, 1511.8, 960.0, 540.0, 1920, 1080};
}

Eigen::Matrix3d k_of(double f, double cx, double cy) {
  Eigen::Matrix3d k;
  k << f, 0, cx, 0, f, cy, 0, 0, 1;
  return k;
}

MeshPoint project(const Eigen::Matrix3d& h, const MeshPoint& p) {
  const Eigen::Vector3d v = h * Eigen::Vector3d(p.x, p.y, 1);
  return {v.x() / v.z(), v.y() / v.z()};
}

double dist(const MeshPoint& a, const MeshPoint& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

TEST(WarpMesh, GlobalShutterIsKRKinverseOnEveryRow) {
  RollingShutterWarp warp(hd());
  const Quat real = Quat::from_axis_angle(Eigen::Vector3d(0.2, 1, -0.3), 0.05);
  const Quat virt = Quat::from_axis_angle(Eigen::Vector3d(1, 0, 0.1), -0.02);
  const std::vector<RowPose> poses(12, RowPose{real, 0, 0});
  warp.set_frame(poses, virt);
  const Eigen::Matrix3d k = k_of(1511.8, 960, 540);
  const Eigen::Matrix3d expected =
      k * to_rotation_matrix(virt) * to_rotation_matrix(real).transpose() * k.inverse();
  std::vector<MeshPoint> mesh(warp.vertex_count());
  warp.forward_mesh(mesh);
  double worst = 0;
  for (int i = 0; i < 12; ++i) {
    for (int j = 0; j < 12; ++j) {
      worst = std::max(worst, dist(mesh[static_cast<std::size_t>(i * 12 + j)],
                                   project(expected, warp.vertex(i, j))));
    }
  }
  EXPECT_LT(worst, 1e-9);
  // A single sample (N = 1) is the same global shutter.
  const std::vector<RowPose> one(1, RowPose{real, 0, 0});
  warp.set_frame(one, virt);
  std::vector<MeshPoint> mesh1(warp.vertex_count());
  warp.forward_mesh(mesh1);
  EXPECT_LT(dist(mesh1[77], mesh[77]), 1e-9);
}

TEST(WarpMesh, ConstantRateRollingShutterMatchesPerRowClosedForm) {
  const int rows = 9, cols = 7;
  WarpMeshParams params;
  params.rows = rows;
  params.cols = cols;
  params.zoom = 1.1;
  RollingShutterWarp warp(hd(), params);
  const Eigen::Vector3d omega(0.5, -3.0, 1.0);  // rad/s
  const FrameTiming frame{1'000'000'000, 10'000'000, 30'000'000};
  auto q_at = [&](TimeNs t) {
    return Quat::from_axis_angle(omega, omega.norm() * static_cast<double>(t) * 1e-9);
  };
  std::vector<TimedQuat> samples;
  for (TimeNs t = 900'000'000; t <= 1'100'000'000; t += 1'000'000) {
    samples.push_back({t, q_at(t)});
  }
  const OrientationTrack track(samples);
  std::vector<RowPose> poses(rows);
  EXPECT_EQ(sample_row_poses(track, std::span<const OisSample>{}, frame, poses), 0);
  const Quat virt = q_at(frame.centre_ns());
  warp.set_frame(poses, virt);
  std::vector<MeshPoint> mesh(warp.vertex_count());
  warp.forward_mesh(mesh);
  const Eigen::Matrix3d k = k_of(1511.8, 960, 540);
  const Eigen::Matrix3d kv = k_of(1.1 * 1511.8, 960, 540);
  double worst = 0;
  for (int i = 0; i < rows; ++i) {
    const TimeNs t_i = frame.t_start_ns + frame.readout_ns * i / (rows - 1);
    const Eigen::Matrix3d h =
        kv * to_rotation_matrix(virt) * to_rotation_matrix(q_at(t_i)).transpose() * k.inverse();
    for (int j = 0; j < cols; ++j) {
      worst = std::max(
          worst, dist(mesh[static_cast<std::size_t>(i * cols + j)], project(h, warp.vertex(i, j))));
    }
  }
  EXPECT_LT(worst, 1e-6);
  // The rolling shutter is visible: top and bottom rows differ by ~3 rad/s · 30 ms · f ≈ 136 px.
  const MeshPoint top = warp.forward({960, 0});
  const MeshPoint bottom_as_top = project(
      kv * to_rotation_matrix(virt) * to_rotation_matrix(poses[0].q).transpose() * k.inverse(),
      {960, 1080});
  EXPECT_GT(dist(warp.forward({960, 1080}), bottom_as_top), 100.0);
  EXPECT_TRUE(std::isfinite(top.x));
}

TEST(WarpMesh, InverseUndoesForwardWithRollingShutter) {
  RollingShutterWarp warp(hd());
  const Eigen::Vector3d omega(2.0, 4.0, -1.0);
  std::vector<RowPose> poses(12);
  for (int s = 0; s < 12; ++s) {
    const double t = 0.030 * s / 11;
    poses[static_cast<std::size_t>(s)] = {Quat::from_axis_angle(omega, omega.norm() * t),
                                          3.0 * s / 11, -2.0 * s / 11};
  }
  warp.set_frame(poses, Quat::from_axis_angle(omega, omega.norm() * 0.015));
  double worst = 0;
  int max_iterations = 0;
  for (double y = 0; y <= 1080; y += 45) {
    for (double x = 0; x <= 1920; x += 80) {
      const MeshPoint out = warp.forward({x, y});
      const InverseResult back = warp.inverse(out);
      EXPECT_TRUE(back.converged);
      max_iterations = std::max(max_iterations, back.iterations);
      worst = std::max(worst, dist(back.p, {x, y}));
    }
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_LE(max_iterations, 4);
  std::vector<MeshPoint> inv(warp.vertex_count());
  EXPECT_EQ(warp.inverse_mesh(inv), 0);
  for (std::size_t v = 0; v < inv.size(); v += 13) {
    const MeshPoint grid = warp.vertex(static_cast<int>(v / 12), static_cast<int>(v % 12));
    EXPECT_LT(dist(warp.forward(inv[v]), grid), 1e-3);
  }
}

TEST(WarpMesh, OisShiftsThePrincipalPoint) {
  RollingShutterWarp warp(hd());
  const std::vector<RowPose> poses(2, RowPose{Quat::identity(), 4.0, -3.0});
  warp.set_frame(poses, Quat::identity());
  const MeshPoint out = warp.forward({100, 200});
  EXPECT_NEAR(out.x, 96.0, 1e-9);
  EXPECT_NEAR(out.y, 203.0, 1e-9);
}

TEST(WarpMesh, RejectsBadParametersAndSizes) {
  WarpMeshParams bad;
  bad.rows = 1;
  EXPECT_THROW(RollingShutterWarp(hd(), bad), std::invalid_argument);
  Intrinsics no_focal = hd();
  no_focal.fx = 0;
  EXPECT_THROW(RollingShutterWarp{no_focal}, std::invalid_argument);
  RollingShutterWarp warp(hd());
  EXPECT_THROW(warp.set_frame({}, Quat::identity()), std::invalid_argument);
  std::vector<MeshPoint> wrong(10);
  EXPECT_THROW(warp.forward_mesh(wrong), std::invalid_argument);
  EXPECT_THROW(warp.inverse_mesh(wrong), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::core
