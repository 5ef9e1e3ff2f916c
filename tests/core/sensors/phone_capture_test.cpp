#include "dvs/core/sensors/phone_capture.hpp"

#include <gtest/gtest.h>

#include "test_files.hpp"

namespace dvs::core {
namespace {

using testing::expect_format_error;
using testing::TempDir;

const std::string kPhoneDir = std::string(DVS_SOURCE_DIR) + "/tests/data/phone";

TEST(PhoneCapture, ReadsTheCommittedCutExactly) {
  SensorWarnings warnings;
  const SensorLog log = read_phone_capture(kPhoneDir, {}, &warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_GT(log.gyro.size(), 500u);
  ASSERT_EQ(log.frames.size(), 2146u);
  // framestamp.txt row 1 is 4.328040426246000454e+06 s.
  EXPECT_EQ(log.frames[0].t_start_ns, 4'328'040'426'246'000);
  EXPECT_EQ(log.frames[0].readout_ns, 33'312'000);
  ASSERT_TRUE(log.intrinsics.has_value());
  EXPECT_EQ(log.intrinsics->width, 800);
  for (std::size_t i = 1; i < log.gyro.size(); ++i) {
    ASSERT_GT(log.gyro[i].t_ns, log.gyro[i - 1].t_ns);
  }
}

TEST(PhoneCapture, AxisMapAndOffsetAreApplied) {
  TempDir dir;
  dir.write("gyro.txt", "1,2,3,10.5\n4,5,6,10.502\n");
  dir.write("framestamp.txt", "10.4\n10.43\n");
  PhoneCaptureOptions opt;
  opt.axis_map << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  opt.gyro_time_offset_ns = -7;
  const SensorLog log = read_phone_capture(dir.str(), opt);
  ASSERT_EQ(log.gyro.size(), 2u);
  EXPECT_EQ(log.gyro[0].t_ns, 10'500'000'000 - 7);
  EXPECT_EQ(log.gyro[1].omega, Eigen::Vector3d(5, -4, 6));
  EXPECT_EQ(log.frames[1].t_start_ns, 10'430'000'000);
}

TEST(PhoneCapture, MalformedInputNamesFileAndLine) {
  TempDir dir;
  const auto gyro_error = [&](const std::string& text, std::size_t line, const std::string& what) {
    const std::string p = dir.write("g.txt", text);
    SensorLogBuilder b(p);
    expect_format_error([&] { read_phone_gyro(p, b); }, line, what);
  };
  gyro_error("1,2,3,4\n1,2,3\n", 2, "4 comma-separated columns");
  gyro_error("1,2,3,4\n1,x,3,5\n", 2, "wy in rad/s");
  gyro_error("1,2,3,4\n1,nan,3,5\n", 2, "finite");
  gyro_error("1,2,3,4\n1,2,3,3\n", 2, "strictly after");
  gyro_error("1,2,3,4\n1,2,3,4.5\n", 2, "gap of at most");
  gyro_error("\n\n", 0, "at least one gyro row");
  gyro_error("wx,wy,wz,t\n", 1, "wx in rad/s");
  const std::string fs = dir.write("fs.txt", "1.0\n1.0,2\n");
  SensorLogBuilder b(fs);
  expect_format_error([&] { read_phone_framestamps(fs, b); }, 2, "1 column");
}

TEST(PhoneCapture, LiveFeedMatchesTheFileReader) {
  TempDir dir;
  const std::string text = "0.1,0.2,0.3,1.000\n0.1,0.2,0.3,1.000\n0.4,0.5,0.6,1.0025\n";
  const std::string p = dir.write("gyro.txt", text);
  SensorWarnings file_warnings;
  SensorLogBuilder file_builder(p, {}, &file_warnings);
  read_phone_gyro(p, file_builder);

  SensorWarnings live_warnings;
  SensorLogBuilder live(p, {}, &live_warnings);
  PhoneGyroParser parser(live, p, {});
  for_each_line_in(text, [&](std::string_view l, std::size_t) { parser.feed_line(l); });
  ASSERT_EQ(live.log().gyro.size(), 2u);
  EXPECT_EQ(live.log().gyro[1].t_ns, file_builder.log().gyro[1].t_ns);
  EXPECT_EQ(live_warnings.size(), 1u);
  EXPECT_EQ(file_warnings.size(), 1u);
}

}  // namespace
}  // namespace dvs::core
