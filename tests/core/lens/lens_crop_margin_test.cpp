// The crop margin through a lens (crop_margin_angle(LensModel, LensModel)) against the mesh
// itself: turning the virtual camera by the margin brings an edge of the crop exactly to the
// frame's edge, and a little more turns it past.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/mesh/warp_mesh.hpp"
#include "dvs/core/online/online_stabilizer.hpp"
#include "test_lenses.hpp"

namespace dvs::core {
namespace {

// The least distance from the frame's border, over the crop's four edge midpoints mapped back
// into the input, over turns of `angle` about x and y both ways (negative: outside the frame).
double least_slack(const LensModel& lens, LensOutput output, double zoom, double angle) {
  WarpMeshParams params;
  params.zoom = zoom;
  RollingShutterWarp warp(lens, params, output);
  const Intrinsics& k = lens.intrinsics();
  double slack = 1e9;
  for (const Eigen::Vector3d axis : {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()}) {
    for (const double sign : {1.0, -1.0}) {
      const Quat v = Quat::from_axis_angle(axis, sign * angle);
      warp.set_frame(std::vector<RowPose>{RowPose{Quat::identity(), 0.0, 0.0}}, v);
      for (const MeshPoint& edge : {MeshPoint{0.0, k.cy}, MeshPoint{double(k.width), k.cy},
                                    MeshPoint{k.cx, 0.0}, MeshPoint{k.cx, double(k.height)}}) {
        const InverseResult r = warp.inverse(edge);
        slack = std::min({slack, r.p.x, k.width - r.p.x, r.p.y, k.height - r.p.y});
      }
    }
  }
  return slack;
}

TEST(LensCropMargin, TurningByTheMarginBringsTheCropToTheFrameEdge) {
  struct Case {
    LensModel lens;
    LensOutput output;
  };
  const double zoom = 1.15;
  for (const Case& c : {Case{test::action_fisheye(), LensOutput::kPinhole},
                        Case{test::action_fisheye(), LensOutput::kSameLens},
                        Case{test::phone_standard(), LensOutput::kPinhole},
                        Case{test::phone_standard(), LensOutput::kSameLens},
                        Case{LensModel::pinhole(test::kActionFrame), LensOutput::kSameLens}}) {
    const bool pinhole = c.lens.is_pinhole();
    online::OnlineOptions o;
    o.intrinsics = c.lens.intrinsics();
    o.mesh.zoom = zoom;
    o.lens = c.lens;
    o.lens_output = c.output;
    // For the pinhole the exact edge angle, to show how far the pinhole formula is off there.
    const double margin = pinhole ? online::crop_margin_angle(c.lens, c.lens.zoomed(zoom))
                                  : online::crop_margin_angle(o);
    const double pinhole_formula = online::crop_margin_angle(o.intrinsics, zoom);
    const double at = least_slack(c.lens, c.output, zoom, margin);
    const double inside = least_slack(c.lens, c.output, zoom, 0.97 * margin);
    const double beyond = least_slack(c.lens, c.output, zoom, 1.03 * margin);
    std::printf(
        "[crop margin] %s -> %s: %.3f deg (pinhole formula %.3f); edge slack at it %.3f "
        "px, at 0.97x %.2f px, at 1.03x %.2f px\n",
        to_string(c.lens.kind()), to_string(c.output), margin * 180 / M_PI,
        pinhole_formula * 180 / M_PI, at, inside, beyond);
    EXPECT_NEAR(at, 0.0, 0.05) << c.lens.describe();
    EXPECT_GT(inside, 0.3) << c.lens.describe();
    EXPECT_LT(beyond, -0.3) << c.lens.describe();
  }
}

TEST(LensCropMargin, APinholeKeepsThePinholeFormulaWhicheverOutput) {
  online::OnlineOptions o;
  o.intrinsics = test::kActionFrame;
  o.mesh.zoom = 1.2;
  const double plain = online::crop_margin_angle(o);
  o.lens = LensModel::pinhole(o.intrinsics);
  EXPECT_EQ(online::crop_margin_angle(o), plain);
  o.lens_output = LensOutput::kSameLens;
  EXPECT_EQ(online::crop_margin_angle(o), plain);
  EXPECT_EQ(plain, online::crop_margin_angle(o.intrinsics, 1.2));
  o.mesh.zoom = 1.0;
  o.lens = test::action_fisheye();
  EXPECT_EQ(online::crop_margin_angle(o), 0.0);  // no crop, no margin
}

}  // namespace
}  // namespace dvs::core
