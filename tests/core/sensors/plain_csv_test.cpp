#include "dvs/core/sensors/plain_csv.hpp"

#include <gtest/gtest.h>

#include "test_files.hpp"

namespace dvs::core {
namespace {

using testing::expect_format_error;
using testing::TempDir;

SensorLog sample_log() {
  SensorLog log;
  log.intrinsics = Intrinsics{1511.8, 1511.8, 959.5, 539.5, 1920, 1080};
  for (int i = 0; i < 5; ++i) {
    log.frames.push_back({i * 33'333'333LL - 5, 8'000'000, 30'000'000});
  }
  for (int i = 0; i < 40; ++i) {
    log.gyro.push_back({i * 5'000'000LL + 1, {std::sin(i * 0.1), 1.0 / 3.0, -i * 1e-3}});
    log.ois.push_back({i * 5'000'000LL + 3, 0.1 * i, -0.7 / (i + 1)});
  }
  return log;
}

TEST(PlainCsv, RoundTripsExactly) {
  const SensorLog log = sample_log();
  TempDir dir;
  write_plain_csv(dir.file("log.csv"), log);
  const SensorLog back = read_plain_csv(dir.file("log.csv"));
  ASSERT_TRUE(back.intrinsics);
  EXPECT_EQ(back.intrinsics->cx, 959.5);
  EXPECT_EQ(back.intrinsics->height, 1080);
  ASSERT_EQ(back.gyro.size(), log.gyro.size());
  ASSERT_EQ(back.ois.size(), log.ois.size());
  ASSERT_EQ(back.frames.size(), log.frames.size());
  for (std::size_t i = 0; i < log.gyro.size(); ++i) {
    EXPECT_EQ(back.gyro[i].t_ns, log.gyro[i].t_ns);
    EXPECT_EQ(back.gyro[i].omega, log.gyro[i].omega);
    EXPECT_EQ(back.ois[i].oy, log.ois[i].oy);
  }
  EXPECT_EQ(back.frames[4].t_start_ns, log.frames[4].t_start_ns);
  EXPECT_EQ(back.frames[4].readout_ns, 30'000'000);
}

TEST(PlainCsv, CommentsAndInterleavingAreFine) {
  const SensorLog log = parse_plain_csv_text(
      "# made by hand\ndvs-sensors,1\ngyro,0,0,0,1\nframe,0,0,0\ngyro,10,0,0,1\n", "h.csv");
  EXPECT_EQ(log.gyro.size(), 2u);
  EXPECT_EQ(log.frames.size(), 1u);
}

TEST(PlainCsv, MalformedRecords) {
  const auto bad = [](const std::string& text, std::size_t line, const std::string& what) {
    SCOPED_TRACE(text);
    expect_format_error([&] { parse_plain_csv_text(text, "p.csv"); }, line, what);
  };
  bad("gyro,0,0,0,1\n", 1, "dvs-sensors,1");
  bad("dvs-sensors,2\n", 1, "dvs-sensors,1");
  bad("dvs-sensors,1\ngyro,0,0,0\n", 2, "5 columns");
  bad("dvs-sensors,1\ngyro,0.5,0,0,0\n", 2, "integer");
  bad("dvs-sensors,1\nimu,0,0,0,0\n", 2, "record kind");
  bad("dvs-sensors,1\nois,0,0,0\nois,0,1,0\n", 3, "strictly after");
  bad("dvs-sensors,1\nintrinsics,0,1,1,1,10,10\n", 2, "fx, fy > 0");
  bad("dvs-sensors,1\nintrinsics,1,1,1,1,10,10\nintrinsics,1,1,1,1,10,10\n", 3, "one intrinsics");
  bad("\n# nothing\n", 0, "no records");
}

}  // namespace
}  // namespace dvs::core
