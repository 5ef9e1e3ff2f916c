#include "dvs/core/sensors/text_fields.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_files.hpp"

namespace dvs::core {
namespace {

using testing::expect_format_error;

const std::string kFile = "f.txt";
const LineRef kAt{&kFile, 7};

std::int64_t ns(std::string_view s) {
  return parse_decimal_scaled(s, 9, kAt, "t");
}

TEST(DecimalScaled, SecondsInScientificNotationBecomeExactNs) {
  EXPECT_EQ(ns("4.328040426741000265e+06"), 4'328'040'426'741'000);
  EXPECT_EQ(ns("4.328040429166999646e+06"), 4'328'040'429'167'000);  // rounds 999.646 up
  EXPECT_EQ(ns("4328040.426246000454"), 4'328'040'426'246'000);
  EXPECT_EQ(ns("0"), 0);
  EXPECT_EQ(ns("-1.5"), -1'500'000'000);
  EXPECT_EQ(ns("+2"), 2'000'000'000);
  EXPECT_EQ(ns(".5"), 500'000'000);
  EXPECT_EQ(ns("5."), 5'000'000'000);
  EXPECT_EQ(ns("1e-9"), 1);
  EXPECT_EQ(ns("4e-10"), 0);
  EXPECT_EQ(ns("5e-10"), 1);  // half rounds away from zero
  EXPECT_EQ(ns("-5e-10"), -1);
  EXPECT_EQ(ns("0.0000000014999"), 1);
  EXPECT_EQ(ns("9.223372036854775807e9"), 9'223'372'036'854'775'807);
  EXPECT_EQ(parse_decimal_scaled("1234.5", 3, kAt, "us"), 1'234'500);
  EXPECT_EQ(parse_decimal_scaled("17", 0, kAt, "ns"), 17);
}

TEST(DecimalScaled, DoubleWouldLoseWhatExactParsingKeeps) {
  // 1e7 s with 1 ns resolution needs 17 digits: a double still rounds it, float32 is 1 s off.
  const std::string s = "10000000.000000001";
  EXPECT_EQ(ns(s), 10'000'000'000'000'001);
  EXPECT_NE(std::llround(std::stod(s) * 1e9), 10'000'000'000'000'001);
}

TEST(DecimalScaled, RefusesWhatIsNotANumberOrOverflows) {
  for (const char* bad : {"", "abc", "1.2.3", "1e", "1e+", "--1", "1,5", "nan", "inf", "0x10",
                          "1 2", "9.3e9", "1e30"}) {
    SCOPED_TRACE(bad);
    expect_format_error([&] { ns(bad); }, 7, "f.txt:7");
  }
  EXPECT_EQ(ns("1e-100000000"), 0);
}

TEST(Doubles, FiniteOnly) {
  EXPECT_DOUBLE_EQ(parse_finite_double(" 3.25 ", kAt, "w"), 3.25);
  EXPECT_DOUBLE_EQ(parse_finite_double("+1e-3", kAt, "w"), 1e-3);
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "1e999", "", "x", "1.0f"}) {
    SCOPED_TRACE(bad);
    expect_format_error([&] { parse_finite_double(bad, kAt, "wx"); }, 7, "wx");
  }
  expect_format_error([&] { parse_int64("12.5", kAt, "id"); }, 7, "integer");
  expect_format_error([&] { parse_int64("99999999999999999999", kAt, "id"); }, 7, "integer");
}

TEST(Split, FieldsAndBlanks) {
  const auto f = split_fields(" a , b,,c ", ',');
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0], "a");
  EXPECT_EQ(f[2], "");
  EXPECT_EQ(f[3], "c");
  const auto b = split_blanks("  1\t2   3 ");
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[2], "3");
  EXPECT_EQ(split_auto("1 2,3").size(), 2u);
}

TEST(Messages, NameFileLineAndWhatWasExpected) {
  try {
    parse_finite_double("oops", kAt, "gyro wx");
    FAIL();
  } catch (const SensorFormatError& e) {
    EXPECT_EQ(e.file(), "f.txt");
    EXPECT_EQ(e.line(), 7u);
    EXPECT_EQ(std::string(e.what()), "f.txt:7: expected gyro wx (a decimal number), found 'oops'");
  }
}

}  // namespace
}  // namespace dvs::core
