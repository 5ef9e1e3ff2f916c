// SensorLog::scaled_to and SensorLog::shifted_by, the one place a log changes frame size or clock.

#include "dvs/core/sensors/sensor_log.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "dvs/core/sensors/reference_camera.hpp"

namespace dvs::core {
namespace {

SensorLog small_log() {
  SensorLog log;
  log.source = "phone/gyro.txt";
  log.intrinsics = Intrinsics{800.0, 810.0, 400.0, 300.0, 800, 600};
  log.gyro = {{10, {0.1, 0.2, 0.3}}, {20, {0.1, 0.2, 0.3}}};
  log.ois = {{15, 8.0, -6.0}, {25, 2.0, 3.0}};
  log.frames = {{100, 5, 30}};
  return log;
}

TEST(SensorLog, ScaledToScalesTheIntrinsicsAndTheOisTogether) {
  const SensorLog log = small_log();
  const SensorLog half = log.scaled_to(400, 200);  // x by 1/2, y by 1/3
  EXPECT_DOUBLE_EQ(half.intrinsics->fx, 400.0);
  EXPECT_DOUBLE_EQ(half.intrinsics->fy, 270.0);
  EXPECT_DOUBLE_EQ(half.intrinsics->cx, 200.0);
  EXPECT_DOUBLE_EQ(half.intrinsics->cy, 100.0);
  EXPECT_EQ(half.intrinsics->width, 400);
  EXPECT_EQ(half.intrinsics->height, 200);
  EXPECT_DOUBLE_EQ(half.ois[0].ox, 4.0);
  EXPECT_DOUBLE_EQ(half.ois[0].oy, -2.0);
  EXPECT_DOUBLE_EQ(half.ois[1].oy, 1.0);
  EXPECT_EQ(half.ois[1].t_ns, 25);
  EXPECT_EQ(half.gyro.size(), 2u);
  EXPECT_DOUBLE_EQ(log.ois[0].ox, 8.0);  // the original is left as it was
  // Already that size, no size, or no intrinsics: nothing changes.
  for (const auto& [w, h] : {std::pair{800, 600}, std::pair{0, 600}, std::pair{400, -1}}) {
    const SensorLog same = log.scaled_to(w, h);
    EXPECT_DOUBLE_EQ(same.intrinsics->fx, 800.0);
    EXPECT_DOUBLE_EQ(same.ois[0].ox, 8.0);
  }
  SensorLog bare = small_log();
  bare.intrinsics.reset();
  EXPECT_DOUBLE_EQ(std::move(bare).scaled_to(400, 300).ois[0].ox, 8.0);
  EXPECT_DOUBLE_EQ(kReferenceCamera.scaled_to(960, 540).fx, 755.9);
}

TEST(SensorLog, ShiftedByMovesTheSensorTimesOntoTheFrameClock) {
  const SensorLog log = small_log().shifted_by(-4);
  EXPECT_EQ(log.gyro[0].t_ns, 6);
  EXPECT_EQ(log.gyro[1].t_ns, 16);
  EXPECT_EQ(log.ois[0].t_ns, 11);
  EXPECT_EQ(log.ois[1].t_ns, 21);
  EXPECT_EQ(log.frames[0].t_start_ns, 100);  // already on the frame clock
}

TEST(SensorLog, ShiftedByRefusesATimeOutsideInt64) {
  const auto expect_refused = [](const SensorLog& log, TimeNs ns, const std::string& what) {
    try {
      (void)log.shifted_by(ns);
      FAIL() << "a shift by " << ns << " must be refused";
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("phone/gyro.txt"), std::string::npos) << m;
      EXPECT_NE(m.find(what), std::string::npos) << m;
    }
  };
  constexpr TimeNs kMax = std::numeric_limits<TimeNs>::max();
  expect_refused(small_log(), kMax - 15, "gyro time");
  SensorLog ois_last = small_log();
  ois_last.gyro = {{-kMax, Eigen::Vector3d::Zero()}};
  expect_refused(ois_last, kMax - 20, "OIS time");
  SensorLog early = small_log();
  early.gyro[0].t_ns = -10;
  expect_refused(early, std::numeric_limits<TimeNs>::min(), "gyro time");
  EXPECT_EQ(small_log().shifted_by(kMax - 25).ois[1].t_ns, kMax);
}

}  // namespace
}  // namespace dvs::core
