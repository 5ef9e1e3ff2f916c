#include "dvs/core/sensors/gcsv.hpp"

#include <gtest/gtest.h>

#include "dvs/core/sensors/axis_map.hpp"
#include "test_files.hpp"

namespace dvs::core {
namespace {

using testing::expect_format_error;
using testing::TempDir;

const std::string kHeader =
    "GYROFLOW IMU LOG\n"
    "version,1.3\n"
    "id,test_cam\n"
    "orientation,YxZ\n"
    "note,a note, with a comma\n"
    "tscale,0.001\n"
    "gscale,0.5\n"
    "ascale,0.25\n"
    "frame_readout_time,15.5\n"
    "frame_readout_direction,1\n";

TEST(Gcsv, ReadsMetadataScalesAndOrientation) {
  const std::string text = kHeader + "time,gx,gy,gz,ax,ay,az\n0,2,4,6,4,0,0\n10,2,2,2,0,4,0\n";
  const GcsvLog g = parse_gcsv_text(text, "a.gcsv");
  EXPECT_EQ(g.meta.version, "1.3");
  EXPECT_EQ(g.meta.id, "test_cam");
  EXPECT_EQ(g.meta.other.at("note"), "a note, with a comma");
  ASSERT_TRUE(g.meta.frame_readout_time_ms);
  EXPECT_DOUBLE_EQ(*g.meta.frame_readout_time_ms, 15.5);
  EXPECT_EQ(g.meta.frame_readout_direction, 1);
  ASSERT_EQ(g.log.gyro.size(), 2u);
  EXPECT_EQ(g.log.gyro[1].t_ns, 10'000'000);  // 10 ms exactly
  // raw (1,2,3) rad/s after gscale; YxZ feeds Gyroflow's axes (up, left, back) with
  // (2, -1, 3), which in our frame (right, down, forward) is (1, -2, -3).
  EXPECT_EQ(g.log.gyro[0].omega, Eigen::Vector3d(1, -2, -3));
  ASSERT_EQ(g.accel.size(), 2u);
  EXPECT_EQ(g.accel[0], Eigen::Vector3d(1, 0, 0));
}

TEST(Gcsv, OffsetAndExplicitMatrixOverride) {
  GcsvOptions opt;
  opt.time_offset_ns = 5;
  opt.axis_map = Eigen::Matrix3d::Identity();
  const GcsvLog g = parse_gcsv_text("CAMERA IMU LOG\nt,gx,gy,gz\n1.5,1,2,3\n", "b.gcsv", opt);
  EXPECT_EQ(g.log.gyro[0].t_ns, 1'500'005);  // default tscale 0.001 s
  EXPECT_EQ(g.log.gyro[0].omega, Eigen::Vector3d(1, 2, 3));
}

TEST(Gcsv, NonPowerOfTenTscaleUsesDoubles) {
  const GcsvLog g =
      parse_gcsv_text("GYROFLOW IMU LOG\ntscale,0.00025\nt,gx,gy,gz\n4,0,0,0\n", "c.gcsv");
  EXPECT_EQ(g.log.gyro[0].t_ns, 1'000'000);
  // A power-of-ten tscale scales the digits exactly, however many there are.
  const GcsvLog us = parse_gcsv_text(
      "GYROFLOW IMU LOG\ntscale,0.000001\nt,gx,gy,gz\n98765432109.876,0,0,0\n", "d.gcsv");
  EXPECT_EQ(us.log.gyro[0].t_ns, 98'765'432'109'876);
}

TEST(Gcsv, MalformedFiles) {
  const auto bad = [](const std::string& text, std::size_t line, const std::string& what) {
    SCOPED_TRACE(text);
    expect_format_error([&] { parse_gcsv_text(text, "x.gcsv"); }, line, what);
  };
  bad("GYRO LOG\n", 1, "GYROFLOW IMU LOG");
  bad("GYROFLOW IMU LOG\norientation,XXZ\n", 2, "orientation like YxZ");
  bad("GYROFLOW IMU LOG\ntscale,-1\n", 2, "tscale > 0");
  bad("GYROFLOW IMU LOG\nframe_readout_direction,7\n", 2, "0, 1, 2 or 3");
  bad("GYROFLOW IMU LOG\nframe_readout_direction,2\n", 2, "not supported yet");
  bad("GYROFLOW IMU LOG\nframe_readout_direction,3\n", 2, "not supported yet");
  bad("GYROFLOW IMU LOG\nt,gx,gy,gz\n0,1,2,3,4\n", 3, "4 columns");
  bad("GYROFLOW IMU LOG\nlonely\n", 2, "key,value");
  bad("GYROFLOW IMU LOG\nt,gx,gz,gy\n", 2, "header");
  bad("GYROFLOW IMU LOG\nt,gx,gy,gz,temp\n", 2, "unexpected column 'temp'");
  bad("GYROFLOW IMU LOG\nt,gx,gy,gz\n0,1,2\n", 3, "4 columns");
  bad("GYROFLOW IMU LOG\nt,gx,gy,gz\n0,1,2,inf\n", 3, "finite");
  bad("GYROFLOW IMU LOG\nt,gx,gy,gz\n5,1,2,3\n4,1,2,3\n", 4, "strictly after");
  bad("GYROFLOW IMU LOG\nversion,1.3\n", 0, "no header row");
  bad("GYROFLOW IMU LOG\nt,gx,gy,gz\n", 0, "at least one sample");
  bad("", 0, "no lines");
}

TEST(Gcsv, WriterRoundTripsExactly) {
  SensorLog log;
  for (int i = 0; i < 50; ++i) {
    log.gyro.push_back({1'000'000'007 + i * 2'500'001LL, {0.1 * i, -0.2 / (i + 1), 1e-7 * i}});
  }
  std::vector<Eigen::Vector3d> accel(log.gyro.size(), Eigen::Vector3d(0.0, 1.0, -0.125));
  GcsvWriteOptions w;
  w.orientation = "zXy";
  w.frame_readout_time_ms = 12.25;
  w.lens_profile = "clip.lens.json";
  TempDir dir;
  const std::string path = dir.file("rt.gcsv");
  write_gcsv(path, log, w, 1'000'000'000, accel);
  GcsvOptions r;
  r.time_offset_ns = 1'000'000'000;
  const GcsvLog back = read_gcsv(path, r);
  EXPECT_EQ(back.meta.orientation, "zXy");
  EXPECT_EQ(back.meta.other.at("lensprofile"), "clip.lens.json");
  for (const char* bad : {"a,b", "two\nlines", ""}) {
    w.lens_profile = bad;
    EXPECT_THROW(format_gcsv(log, w), std::invalid_argument) << bad;
  }
  EXPECT_DOUBLE_EQ(*back.meta.frame_readout_time_ms, 12.25);
  ASSERT_EQ(back.log.gyro.size(), log.gyro.size());
  for (std::size_t i = 0; i < log.gyro.size(); ++i) {
    EXPECT_EQ(back.log.gyro[i].t_ns, log.gyro[i].t_ns);
    EXPECT_EQ(back.log.gyro[i].omega, log.gyro[i].omega);
    EXPECT_EQ(back.accel[i], accel[i]);
  }
}

TEST(Gcsv, FilesAsRealLoggersWriteThem) {
  // MotionCam ends rows with a comma, some loggers leave a key empty, Windows tools write CRLF.
  const std::string text =
      "GYROFLOW IMU LOG\r\nversion,1.3\r\nid,motioncam\r\norientation,yxz\r\nmscale,\r\n"
      "lensprofile,Sony/a7s3_24mm.json\r\nvendor_key,42\r\ntscale,0.001\r\n"
      "time,gx,gy,gz,\r\n0,0.1,0.2,0.3,\r\n1,0.1,0.2,0.3,\r\n";
  const GcsvLog g = parse_gcsv_text(text, "mc.gcsv");
  ASSERT_EQ(g.log.gyro.size(), 2u);
  EXPECT_EQ(g.log.gyro[1].t_ns, 1'000'000);
  EXPECT_EQ(g.log.gyro[0].omega, Eigen::Vector3d(0.1, 0.2, 0.3));  // yxz: camera frame as is
  EXPECT_DOUBLE_EQ(g.meta.mscale, 1.0);
  EXPECT_EQ(g.meta.other.at("mscale"), "");
  EXPECT_EQ(g.meta.other.at("lensprofile"), "Sony/a7s3_24mm.json");
  EXPECT_EQ(g.meta.other.at("vendor_key"), "42");
  EXPECT_TRUE(g.meta.orientation_given);
}

TEST(Gcsv, MissingOrientationMeansGyroflowsDefault) {
  const GcsvLog g = parse_gcsv_text("GYROFLOW IMU LOG\nt,gx,gy,gz\n0,1,2,3\n", "e.gcsv");
  EXPECT_FALSE(g.meta.orientation_given);
  EXPECT_EQ(g.meta.orientation, "xzY");
  // xzY feeds Gyroflow (-1, -3, 2): camera (-g_y, -g_x, -g_z) = (3, 1, -2).
  EXPECT_EQ(g.log.gyro[0].omega, Eigen::Vector3d(3, 1, -2));
}

TEST(Gcsv, LiveParserSeesEveryRow) {
  SensorLogBuilder b("live");
  b.keep_samples(false);
  GcsvParser p(b, "live");
  int n = 0;
  p.on_sample = [&](const GcsvSample& s) { n += s.accel ? 0 : 1; };
  for (const char* l : {"GYROFLOW IMU LOG", "tscale,1", "t,gx,gy,gz", "0,0,0,1", "0.01,0,0,2"}) {
    p.feed_line(l);
  }
  p.finish();
  EXPECT_EQ(n, 2);
  EXPECT_TRUE(p.in_data());
}

}  // namespace
}  // namespace dvs::core
