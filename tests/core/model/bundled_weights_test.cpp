// The default weights in weights/ load and stabilize the real phone capture's gyro fixture.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/sensors/phone_capture.hpp"

namespace dvs::core::model {
namespace {

// Rotation change between consecutive frame-to-frame rotations (a second difference), radians.
double jerk(const Quat& a, const Quat& b, const Quat& c) {
  return angle_between(c * conjugate(b), b * conjugate(a));
}

TEST(BundledWeights, LoadAndGiveASmootherPathThanTheRealCamera) {
  const std::string weights = std::string(DVS_SOURCE_DIR) + "/weights/dvs_default.dvsw";
  OnlineModel m = OnlineModel::load(weights);  // its own soft threshold, as dvs_run uses it
  PhoneCaptureOptions po;
  po.axis_map << 0, 1, 0, 1, 0, 0, 0, 0, 1;  // tests/data/phone/SYNC.md
  const SensorLog log = read_phone_capture(std::string(DVS_SOURCE_DIR) + "/tests/data/phone", po);
  const OrientationTrack real = OrientationTrack::from_gyro(log.gyro);
  std::vector<Quat> v, r;
  std::vector<float> zero_flow;
  if (m.options().use_flow) {
    const auto& c = m.network().config();
    zero_flow.assign(static_cast<std::size_t>(c.in_channels) * c.in_h * c.in_w, 0.0f);
  }
  double max_dev = 0.0;
  // Frames 100..147 have the whole ±0.44 s pose window inside the fixture's gyro.
  for (std::size_t k = 100; k <= 147; ++k) {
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
  EXPECT_LT(jv, 0.8 * jr) << "virtual jerk " << jv << " real jerk " << jr;
}

}  // namespace
}  // namespace dvs::core::model
