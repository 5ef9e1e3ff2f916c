#include "dvs/core/sensors/paper_dataset.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "dvs/core/sensors/flo.hpp"
#include "test_files.hpp"

namespace dvs::core {
namespace {

using testing::expect_format_error;
using testing::TempDir;

// Two frames 1 s apart; the OIS clock runs 500 ms behind the gyro clock.
void write_small_dataset(const TempDir& dir) {
  dir.write("video_frame.txt",
            "1000000000,10000000,0.5,30000000,500000000,1.0,0\n"
            "1033000000 10000001 0.5 30000000 533000000 1.0 1\n");
  dir.write("video_gyro.txt",
            "1000000.000,0.1,0.2,0.3,123,0\n"
            "1002500.5,0.4,0.5,0.6,124,0\n");
  dir.write("video_ois.txt",
            "0,4032,-2016,510000000\n"
            "1,40.32,0,540000000\n");
  std::filesystem::create_directories(dir.file("flo"));
  FlowField f;
  f.width = 2;
  f.height = 1;
  f.uv = {1, 2, 3, 4};
  write_flo(dir.file("flo/000001.flo"), f);
  write_flo(dir.file("flo/000000.flo"), f);
}

TEST(PaperDataset, AppliesShiftSwapAndClocks) {
  TempDir dir;
  write_small_dataset(dir);
  const PaperDataset d = read_paper_dataset(dir.str());
  ASSERT_EQ(d.log.frames.size(), 2u);
  EXPECT_EQ(d.log.frames[0].t_start_ns, 1'000'000'000 - 5'000'000);  // exposure/2 earlier
  EXPECT_EQ(d.log.frames[1].t_start_ns, 1'033'000'000 - 5'000'000);  // 10000001/2 = 5000000
  EXPECT_EQ(d.log.frames[0].readout_ns, 30'000'000);
  ASSERT_EQ(d.log.gyro.size(), 2u);
  EXPECT_EQ(d.log.gyro[0].t_ns, 1'000'000'000);
  EXPECT_EQ(d.log.gyro[1].t_ns, 1'002'500'500);
  EXPECT_EQ(d.log.gyro[0].omega, Eigen::Vector3d(-0.2, -0.1, -0.3));  // (-wy, -wx, -wz)
  ASSERT_EQ(d.log.ois.size(), 2u);
  EXPECT_EQ(d.log.ois[0].t_ns, 1'010'000'000);  // + (1000000000 - 500000000)
  EXPECT_DOUBLE_EQ(d.log.ois[0].ox, 1920.0);
  EXPECT_DOUBLE_EQ(d.log.ois[0].oy, -960.0);
  EXPECT_DOUBLE_EQ(d.log.ois[1].ox, 19.2);
  ASSERT_EQ(d.flow_forward.size(), 2u);
  EXPECT_NE(d.flow_forward[0].find("000000.flo"), std::string::npos);
  EXPECT_TRUE(d.flow_backward.empty());
  EXPECT_TRUE(d.video_path.empty());
  EXPECT_EQ(d.frame_rows[1].frame_id, 1);
}

TEST(PaperDataset, MissingAndMalformedFiles) {
  TempDir dir;
  expect_format_error([&] { read_paper_dataset(dir.str()); }, 0, "*frame*.txt");
  write_small_dataset(dir);
  dir.write("video_gyro.txt", "1000000,0.1,0.2,0.3,123\n");
  expect_format_error([&] { read_paper_dataset(dir.str()); }, 1, "6 columns");
  dir.write("video_gyro.txt", "1000000,0.1,0.2,0.3,123,0\n999999,0.1,0.2,0.3,123,0\n");
  expect_format_error([&] { read_paper_dataset(dir.str()); }, 2, "strictly after");
  dir.write("video_gyro.txt", "1000000,0.1,0.2,0.3,123,0\n");
  dir.write("video_frame.txt", "1,2,3,4,5,6\n");
  expect_format_error([&] { read_paper_dataset(dir.str()); }, 1, "7 columns");
  dir.write("video_frame.txt", "-9223372036854775807,4,0,0,0,1,0\n");
  expect_format_error([&] { read_paper_dataset(dir.str()); }, 1, "within int64");
  dir.write("other_frame.txt", "1,2,3,4,5,6,7\n");
  expect_format_error([&] { read_paper_dataset(dir.str()); }, 0, "one *frame* file");
}

TEST(PaperDataset, WriterRoundTrips) {
  SensorLog log;
  for (int i = 0; i < 6; ++i) {
    log.frames.push_back({2'000'000'000LL + i * 33'366'667LL, 8'000'001, 29'000'000});
  }
  for (int i = 0; i < 60; ++i) {
    log.gyro.push_back({1'990'000'000LL + i * 4'000'123LL, {0.01 * i, -1.0 / 7.0, 0.3}});
  }
  for (int i = 0; i < 20; ++i) {
    log.ois.push_back({2'000'000'000LL + i * 10'000'000LL, 0.5 * i, -0.125 * i});
  }
  TempDir dir;
  PaperWriteOptions w;
  w.ois_clock_offset_ns = 123'456'789;
  w.prefix = "clip_";
  write_paper_dataset(dir.str(), log, w);
  const PaperDataset d = read_paper_dataset(dir.str());
  ASSERT_EQ(d.log.frames.size(), log.frames.size());
  ASSERT_EQ(d.log.gyro.size(), log.gyro.size());
  ASSERT_EQ(d.log.ois.size(), log.ois.size());
  for (std::size_t i = 0; i < log.frames.size(); ++i) {
    EXPECT_EQ(d.log.frames[i].t_start_ns, log.frames[i].t_start_ns);
    EXPECT_EQ(d.log.frames[i].exposure_ns, log.frames[i].exposure_ns);
  }
  for (std::size_t i = 0; i < log.gyro.size(); ++i) {
    EXPECT_EQ(d.log.gyro[i].t_ns, log.gyro[i].t_ns);
    EXPECT_EQ(d.log.gyro[i].omega, log.gyro[i].omega);
  }
  for (std::size_t i = 0; i < log.ois.size(); ++i) {
    EXPECT_EQ(d.log.ois[i].t_ns, log.ois[i].t_ns);
    EXPECT_NEAR(d.log.ois[i].ox, log.ois[i].ox, 1e-12);
    EXPECT_NEAR(d.log.ois[i].oy, log.ois[i].oy, 1e-12);
  }
}

}  // namespace
}  // namespace dvs::core
