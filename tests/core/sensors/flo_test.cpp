#include "dvs/core/sensors/flo.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "dvs/core/sensors/sensor_error.hpp"
#include "test_files.hpp"

namespace dvs::core {
namespace {

using testing::expect_format_error;
using testing::TempDir;

FlowField ramp(int w, int h) {
  FlowField f;
  f.width = w;
  f.height = h;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      f.uv.push_back(0.5f * x);
      f.uv.push_back(-0.25f * y);
    }
  }
  return f;
}

TEST(Flo, RoundTrip) {
  TempDir dir;
  const FlowField f = ramp(7, 3);
  write_flo(dir.file("a.flo"), f);
  const FlowField back = read_flo(dir.file("a.flo"));
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 3);
  EXPECT_EQ(back.uv, f.uv);
  EXPECT_EQ(back.u(6, 2), 3.0f);
  EXPECT_EQ(back.v(6, 2), -0.5f);
  // The tag bytes spell PIEH.
  EXPECT_EQ(format_flo(f).substr(0, 4), "PIEH");
}

TEST(Flo, RefusesBadFiles) {
  const std::string good = format_flo(ramp(4, 2));
  expect_format_error([&] { parse_flo(good.substr(0, 8), "f.flo"); }, 0, "12 bytes");
  std::string tag = good;
  tag[0] = 'X';
  expect_format_error([&] { parse_flo(tag, "f.flo"); }, 0, "202021.25");
  expect_format_error([&] { parse_flo(good.substr(0, good.size() - 4), "f.flo"); }, 0,
                      "76 bytes for 4x2");
  std::string neg = good;
  const std::int32_t minus = -4;
  std::memcpy(neg.data() + 4, &minus, 4);
  expect_format_error([&] { parse_flo(neg, "f.flo"); }, 0, "width and height");
  std::string nan = good;
  const float q = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + 12 + 4 * 3, &q, 4);
  expect_format_error([&] { parse_flo(nan, "f.flo"); }, 0, "NaN at value 3");
  TempDir dir;
  expect_format_error([&] { read_flo(dir.file("none.flo")); }, 0, "readable");
}

}  // namespace
}  // namespace dvs::core
