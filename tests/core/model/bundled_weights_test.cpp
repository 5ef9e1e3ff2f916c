// The default weights in weights/ load and stabilize the bundled real phone sample's gyro, read
// as dvs_run reads it (core::open_recording on tests/data/phone-sample/sample.sensors.csv: its
// physical camera-frame rates, the capture's XYZ axes baked in; tests/data/phone/SYNC.md). The
// flow input is zero here (core has no DIS); tests/video/bundled_weights_video_test.cpp runs the
// weights with their flow through dvs_run's pipeline and judges the output's pictures: a check
// of the path alone cannot tell the axis convention (fed the negated gyro this test passes all
// the same: largest turn 2.25 deg, jerk 0.0247 rad, against 2.33 deg and 0.0269 with the right
// one), the pictures can (3.017 px of shake out of 1.602 px in, against 0.413 px).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/recording/recording.hpp"

namespace dvs::core::model {
namespace {

// Rotation change between consecutive frame-to-frame rotations (a second difference), radians.
double jerk(const Quat& a, const Quat& b, const Quat& c) {
  return angle_between(c * conjugate(b), b * conjugate(a));
}

TEST(BundledWeights, LoadAndGiveASmootherPathThanTheRealCamera) {
  const std::string weights = std::string(DVS_SOURCE_DIR) + "/weights/dvs_default.dvsw";
  OnlineModel m = OnlineModel::load(weights);  // its own soft threshold, as dvs_run uses it
  const Recording rec =
      open_recording(std::string(DVS_SOURCE_DIR) + "/tests/data/phone-sample/sample.sensors.csv");
  const SensorLog& log = rec.log;
  ASSERT_EQ(log.frames.size(), 103u);
  const OrientationTrack real = OrientationTrack::from_gyro(log.gyro);
  std::vector<Quat> v, r;
  std::vector<float> zero_flow;
  if (m.options().use_flow) {
    const auto& c = m.network().config();
    zero_flow.assign(static_cast<std::size_t>(c.in_channels) * c.in_h * c.in_w, 0.0f);
  }
  double max_dev = 0.0;
  // Every frame has the whole ±0.44 s pose window inside the log (1 s either side).
  for (std::size_t k = 0; k < log.frames.size(); ++k) {
    const TimeNs t = log.frames[k].centre_ns();
    const OnlineModel::Step s = m.step(real, t, zero_flow);
    ASSERT_TRUE(std::isfinite(s.virtual_pose.w));
    EXPECT_NEAR(norm(s.virtual_pose), 1.0, 1e-9);
    v.push_back(s.virtual_pose);
    r.push_back(real.at(t).q);
    max_dev = std::max(max_dev, angle_between(s.virtual_pose, r.back()));
  }
  // Sane: the virtual camera stays near the real one (well inside a usual crop) ...
  EXPECT_LT(max_dev, 6.0 * 3.14159265358979 / 180.0);
  // ... and moves more smoothly than it.
  double jv = 0.0, jr = 0.0;
  for (std::size_t k = 2; k < v.size(); ++k) {
    jv += jerk(v[k - 2], v[k - 1], v[k]);
    jr += jerk(r[k - 2], r[k - 1], r[k]);
  }
  std::printf(
      "bundled sample, %zu frames: largest turn from the real camera %.2f deg, jerk %.4f "
      "against the real camera's %.4f rad\n",
      v.size(), max_dev * 180.0 / 3.14159265358979, jv, jr);
  EXPECT_LT(jv, 0.8 * jr) << "virtual jerk " << jv << " real jerk " << jr;
}

}  // namespace
}  // namespace dvs::core::model
