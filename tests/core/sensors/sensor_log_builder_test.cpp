#include "dvs/core/sensors/sensor_log_builder.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "test_files.hpp"

namespace dvs::core {
namespace {

using testing::expect_format_error;
using testing::TempDir;

const std::string kFile = "live";

LineRef at(std::size_t line) {
  return {&kFile, line};
}

TEST(Builder, DropsExactDuplicatesWithAWarning) {
  SensorWarnings warnings;
  SensorLogBuilder b("live", {}, &warnings);
  EXPECT_TRUE(b.add_gyro({1000, {1, 2, 3}}, at(1)));
  EXPECT_FALSE(b.add_gyro({1000, {1, 2, 3}}, at(2)));
  EXPECT_TRUE(b.add_gyro({2000, {1, 2, 3}}, at(3)));
  EXPECT_EQ(b.log().gyro.size(), 2u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].line, 2u);
  EXPECT_NE(warnings[0].to_string().find("duplicate"), std::string::npos);
}

TEST(Builder, RefusesTimeGoingBackOrRepeatedWithOtherValues) {
  SensorLogBuilder b("live");
  b.add_gyro({1000, {1, 2, 3}}, at(1));
  expect_format_error([&] { b.add_gyro({1000, {1, 2, 4}}, at(2)); }, 2, "strictly after");
  expect_format_error([&] { b.add_gyro({999, {1, 2, 3}}, at(3)); }, 3, "strictly after");
  expect_format_error(
      [&] {
        b.add_gyro({2000, {std::numeric_limits<double>::quiet_NaN(), 0, 0}}, at(4));
      },
      4, "finite");
  b.add_frame({0, 10, 20}, at(5));
  expect_format_error([&] { b.add_frame({0, 10, 21}, at(6)); }, 6, "frame time");
  expect_format_error([&] { b.add_frame({5, -1, 21}, at(7)); }, 7, "non-negative");
}

TEST(Builder, GapsAreErrorsOrWarningsByPolicy) {
  SensorLimits limits;
  limits.max_gyro_gap_ns = 10;
  SensorLogBuilder strict("live", limits);
  strict.add_gyro({0, {0, 0, 0}}, at(1));
  expect_format_error([&] { strict.add_gyro({11, {0, 0, 0}}, at(2)); }, 2, "gap of at most 10 ns");
  EXPECT_TRUE(strict.add_gyro({10, {0, 0, 0}}, at(3)));

  limits.gap_policy = GapPolicy::kWarn;
  SensorWarnings warnings;
  SensorLogBuilder lenient("live", limits, &warnings);
  lenient.add_gyro({std::numeric_limits<TimeNs>::min(), {0, 0, 0}}, at(1));
  EXPECT_TRUE(lenient.add_gyro({std::numeric_limits<TimeNs>::max(), {0, 0, 0}}, at(2)));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].message.find("gap"), std::string::npos);
}

TEST(Builder, LiveModeKeepsOnlyWhatItNeeds) {
  SensorLogBuilder b("live");
  b.keep_samples(false);
  int seen = 0;
  b.on_gyro = [&](const GyroSample&) { ++seen; };
  for (int i = 0; i < 100; ++i) {
    b.add_gyro({i * 1000, {0, 0, 0.5 * i}}, at(static_cast<std::size_t>(i + 1)));
  }
  EXPECT_EQ(seen, 100);
  EXPECT_EQ(b.gyro_count(), 100u);
  EXPECT_TRUE(b.log().gyro.empty());
  expect_format_error([&] { b.add_gyro({50, {0, 0, 0}}, at(101)); }, 101, "strictly after");
}

TEST(Files, MissingEmptyAndHugeFilesAreRefused) {
  TempDir dir;
  const auto noop = [](std::string_view, std::size_t) {};
  expect_format_error([&] { for_each_line(dir.file("nope.txt"), {}, noop); }, 0, "readable file");
  const std::string empty = dir.write("empty.txt", "");
  expect_format_error([&] { for_each_line(empty, {}, noop); }, 0, "non-empty file");
  SensorLimits small;
  small.max_file_bytes = 8;
  const std::string big = dir.write("big.txt", "123456789\n");
  expect_format_error([&] { for_each_line(big, small, noop); }, 0, "at most 8 bytes");
}

TEST(Files, LinesAreNumberedAndLoseTheirLineEnds) {
  std::vector<std::string> lines;
  for_each_line_in("a\r\nb\n\nc", [&](std::string_view l, std::size_t n) {
    lines.push_back(std::to_string(n) + ":" + std::string(l));
  });
  EXPECT_EQ(lines, (std::vector<std::string>{"1:a", "2:b", "3:", "4:c"}));
}

}  // namespace
}  // namespace dvs::core
