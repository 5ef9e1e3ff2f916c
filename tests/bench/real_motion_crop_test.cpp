// bench/real_motion's crop: each zoom of the sweep is scored with dvs_run's crop limit at that
// zoom, so a path held at the limit keeps exactly the FOV 1 / zoom; and the figures compared at
// --target-fov are read off each method's curve at that kept FOV, not at a neighbouring one.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fov_curve.hpp"
#include "sweep_methods.hpp"

namespace dvs::bench_rm {
namespace {

// A 640x360 clip at W/f 1.27 (the harness's) whose real camera shakes by 4 degrees about every
// axis, far beyond the crop's room.
Clip shaky_clip() {
  Clip c;
  c.split = "val";
  c.kind = "real";
  c.name = "shaky";
  const double f = 640.0 / 1.27;
  c.camera = {f, f, 320.0, 180.0, 640, 360};
  for (int k = 0; k < 120; ++k) {
    const double t = k / 30.0;
    const double a = 4.0 * M_PI / 180.0;
    const Eigen::Vector3d w(a * std::sin(2.1 * t), a * std::sin(1.3 * t + 1.0),
                            a * std::sin(0.7 * t + 2.0));
    c.times.push_back(static_cast<core::TimeNs>(t * 1e9));
    c.real.push_back(core::smoothing::rotation_exp(w));
  }
  return c;
}

TEST(HarnessCrop, APathHeldAtTheLimitKeepsTheFovOfItsZoom) {
  const Clip c = shaky_clip();
  // A virtual camera held still: the limit must hold it at every frame.
  const std::vector<core::Quat> still(c.real.size(), core::Quat::identity());
  for (const double zoom : {1.05, 1.15, 1.3}) {
    const Score s = score_path(still, c, zoom);
    EXPECT_GT(s.at_limit, 0.3) << zoom;  // held where the shake exceeds the room
    EXPECT_NEAR(s.crop.max_zoom, zoom, 0.003) << zoom;
    EXPECT_NEAR(s.crop.fov_kept, 1.0 / zoom, 0.002) << zoom;
  }
  // Unlimited (zoom 1 scores without a limit): the same path needs far more crop.
  EXPECT_GT(score_path(still, c, 1.0).crop.max_zoom, 1.3);
}

TEST(HarnessCrop, FiguresAreReadAtTheKeptFovAsked) {
  // (kept FOV, jitter) per zoom: a method that keeps 0.80 .. 0.95.
  const std::vector<std::pair<double, double>> curve = {
      {0.95, 3.0}, {0.90, 2.0}, {0.85, 1.5}, {0.80, 1.0}};
  EXPECT_NEAR(value_at_fov(curve, 0.87), 1.7, 1e-12);
  EXPECT_NEAR(value_at_fov(curve, 0.90), 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(value_at_fov(curve, 0.70), 1.0);    // the path already fits: flat
  EXPECT_TRUE(std::isnan(value_at_fov(curve, 0.97)));  // it cannot keep that much
  EXPECT_TRUE(std::isnan(value_at_fov({}, 0.87)));
}

}  // namespace
}  // namespace dvs::bench_rm
