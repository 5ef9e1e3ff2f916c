// model::rotation_flow against the warp's own projection (RollingShutterWarp, whose convention
// the oracle-clip tests pin to a renderer dvs did not write) and against a brute-force search of
// the rolling-shutter row; the residual option's header key. tests/video/rotation_flow_oracle_test
// checks it against DIS flow on the oracle clip.
#include "dvs/core/model/rotation_flow.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dvs/core/mesh/warp_mesh.hpp"
#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/motion/orientation_track.hpp"

namespace dvs::core::model {
namespace {

constexpr int kW = 12, kH = 8;
constexpr TimeNs kMs = 1'000'000;

Intrinsics camera() {
  return {500.0, 510.0, 318.0, 183.0, 640, 360};
}

// A camera turning at a constant rate `rate` (rad/s, camera axes) from a tilted start, sampled
// every millisecond over [−1 s, 1 s].
OrientationTrack turning(const Eigen::Vector3d& rate) {
  std::vector<TimedQuat> s;
  const Quat start = Quat::from_axis_angle(Eigen::Vector3d(0.3, -0.2, 0.9), 0.4);
  for (TimeNs t = -1000 * kMs; t <= 1000 * kMs; t += kMs) {
    const double sec = static_cast<double>(t) * 1e-9;
    s.push_back({t, normalized(Quat::from_axis_angle(rate, rate.norm() * sec) * start)});
  }
  return OrientationTrack(std::move(s));
}

std::vector<float> flow_of(const OrientationTrack& poses, const FlowPairGeometry& g) {
  std::vector<float> out(4 * kW * kH);
  rotation_flow(poses, g, kW, kH, out);
  return out;
}

TEST(RotationFlow, NoMotionGivesZero) {
  const OrientationTrack still = turning(Eigen::Vector3d::Zero());
  for (const float v : flow_of(still, {0, 33 * kMs, 20 * kMs, camera()})) {
    EXPECT_NEAR(v, 0.0f, 1e-12);
  }
}

// Global shutter: the flow is where the warp K·R(V)·R(q)⁻¹·K⁻¹ with q the first frame's pose and
// V the second's takes each cell centre, in flow_input's units; forward and backward alike.
TEST(RotationFlow, GlobalShutterIsTheWarpsHomography) {
  const OrientationTrack poses = turning(Eigen::Vector3d(0.4, -1.1, 0.3));
  const Intrinsics k = camera();
  const TimeNs ta = 10 * kMs, tb = 43 * kMs;
  const std::vector<float> f = flow_of(poses, {ta, tb, 0, k});
  const int plane = kW * kH;
  double largest = 0.0;
  for (int dir = 0; dir < 2; ++dir) {
    RollingShutterWarp warp(k);
    const RowPose from{poses.at(dir == 0 ? ta : tb).q};
    warp.set_frame({&from, 1}, poses.at(dir == 0 ? tb : ta).q);
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const MeshPoint p{(x + 0.5) * k.width / kW, (y + 0.5) * k.height / kH};
        const MeshPoint q = warp.forward(p);
        const int i = y * kW + x;
        EXPECT_NEAR(f[2 * dir * plane + i], (q.x - p.x) / k.width, 1e-6);
        EXPECT_NEAR(f[(2 * dir + 1) * plane + i], (q.y - p.y) / k.height, 1e-6);
        largest = std::max(largest, std::abs(q.x - p.x));
      }
    }
  }
  EXPECT_GT(largest, 10.0);  // the motion is large enough for a sign slip to show
}

// Rolling shutter: a point of row y (read at its own time) lands on the row y' of the other
// frame whose own time's pose maps it there. Found here by bisection on the row, independent of
// rotation_flow's fixed-point steps.
TEST(RotationFlow, RollingShutterFindsTheRowOfItsOwnTime) {
  const OrientationTrack poses = turning(Eigen::Vector3d(1.5, 0.5, 0.2));  // mostly tilt: rows move
  const Intrinsics k = camera();
  const TimeNs readout = 25 * kMs, ta = 100 * kMs, tb = 133 * kMs;
  const std::vector<float> f = flow_of(poses, {ta, tb, readout, k});
  const std::vector<float> global = flow_of(poses, {ta, tb, 0, k});
  const auto row_time = [&](TimeNs centre, double y) {
    return centre + static_cast<TimeNs>(readout * (y / k.height - 0.5));
  };
  const auto project = [&](TimeNs t, const Eigen::Vector3d& d) {
    const Eigen::Vector3d c = to_rotation_matrix(poses.at(t).q) * d;
    return Eigen::Vector2d(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
  };
  const int plane = kW * kH;
  double rs_effect = 0.0;
  for (int dir = 0; dir < 2; ++dir) {
    const TimeNs from = dir == 0 ? ta : tb, to = dir == 0 ? tb : ta;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const double px = (x + 0.5) * k.width / kW, py = (y + 0.5) * k.height / kH;
        const Eigen::Vector3d d = to_rotation_matrix(poses.at(row_time(from, py)).q).transpose() *
                                  Eigen::Vector3d((px - k.cx) / k.fx, (py - k.cy) / k.fy, 1.0);
        // g(r) = row of the projection at row r's time, minus r: decreasing through its root.
        double lo = -2.0 * k.height, hi = 3.0 * k.height;
        for (int it = 0; it < 200; ++it) {
          const double mid = 0.5 * (lo + hi);
          (project(row_time(to, mid), d).y() - mid > 0.0 ? lo : hi) = mid;
        }
        const Eigen::Vector2d q = project(row_time(to, lo), d);
        const int i = y * kW + x;
        EXPECT_NEAR(f[2 * dir * plane + i] * k.width, q.x() - px, 2e-3);
        EXPECT_NEAR(f[(2 * dir + 1) * plane + i] * k.height, q.y() - py, 2e-3);
        const double dv = f[(2 * dir + 1) * plane + i] - global[(2 * dir + 1) * plane + i];
        rs_effect = std::max(rs_effect, std::abs(dv) * k.height);
      }
    }
  }
  EXPECT_GT(rs_effect, 1.0);  // the readout moves the flow by pixels here: the rows matter
}

TEST(RotationFlow, SubtractLeavesTheResidualAndChecksSizes) {
  const OrientationTrack poses = turning(Eigen::Vector3d(0.2, 0.7, -0.1));
  const FlowPairGeometry g{0, 33 * kMs, 20 * kMs, camera()};
  std::vector<float> flow = flow_of(poses, g);
  for (float& v : flow) {
    v += 0.25f;
  }
  subtract_rotation_flow(poses, g, kW, kH, flow);
  for (const float v : flow) {
    EXPECT_NEAR(v, 0.25f, 1e-6);
  }
  std::vector<float> wrong(4 * kW * kH - 1);
  EXPECT_THROW(rotation_flow(poses, g, kW, kH, wrong), std::invalid_argument);
  FlowPairGeometry no_focal = g;
  no_focal.camera.fx = 0.0;
  EXPECT_THROW(rotation_flow(poses, no_focal, kW, kH, flow), std::invalid_argument);
}

TEST(RotationFlow, HeaderKeyDefaultsToRawAndIsWrittenOnlyForResidual) {
  ModelOptions o;
  EXPECT_EQ(model_header(o).count("model.flow_input"), 0u);  // raw files stay as they were
  EXPECT_EQ(model_options_from_header({}).flow_input, FlowInputKind::kRaw);
  o.flow_input = FlowInputKind::kResidual;
  EXPECT_EQ(model_header(o).at("model.flow_input"), "residual");
  EXPECT_EQ(model_options_from_header(model_header(o)).flow_input, FlowInputKind::kResidual);
  EXPECT_EQ(model_options_from_header({{"model.flow_input", "raw"}}).flow_input,
            FlowInputKind::kRaw);
  EXPECT_THROW(model_options_from_header({{"model.flow_input", "residuals"}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace dvs::core::model
