// Absurd angular rates (a wrong scale, a damaged file: 1e300 rad/s) are refused by every reader,
// naming the line, instead of giving garbage frames.
#include <gtest/gtest.h>

#include <limits>

#include "dvs/core/sensors/gcsv.hpp"
#include "dvs/core/sensors/sensor_log_builder.hpp"
#include "test_files.hpp"

namespace dvs::core {
namespace {

using testing::expect_format_error;

const std::string kHeader =
    "GYROFLOW IMU LOG\n"
    "version,1.3\n"
    "tscale,0.001\n"
    "gscale,1\n"
    "t,gx,gy,gz\n";

TEST(GyroRateLimit, GcsvValueOf1e300IsRefusedNamingTheLine) {
  expect_format_error([&] { parse_gcsv_text(kHeader + "0,0,0,0\n10,1e300,0,0\n", "a.gcsv"); }, 7,
                      "angular rates within +-1000 rad/s");
  // Large only after the file's scale: still refused.
  const std::string scaled =
      "GYROFLOW IMU LOG\nversion,1.3\ntscale,0.001\ngscale,1000\nt,gx,gy,gz\n0,0,0,2\n";
  expect_format_error([&] { parse_gcsv_text(scaled, "b.gcsv"); }, 6, "b.gcsv");
}

TEST(GyroRateLimit, RealRatesPassAndTheLimitIsInclusive) {
  const GcsvLog g = parse_gcsv_text(kHeader + "0,35,-35,0\n10,1000,0,-1000\n", "c.gcsv");
  ASSERT_EQ(g.log.gyro.size(), 2u);
  SensorLogBuilder b("feed");
  EXPECT_TRUE(b.add_gyro({0, {999.0, 0, 0}}, {}));
  EXPECT_THROW(b.add_gyro({1, {0, -1000.5, 0}}, {}), SensorFormatError);
  SensorLimits wide;
  wide.max_gyro_rad_s = 1e4;
  SensorLogBuilder c("feed", wide);
  EXPECT_TRUE(c.add_gyro({0, {5000.0, 0, 0}}, {}));
}

}  // namespace
}  // namespace dvs::core
