#include "dvs/core/recording/recording.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "../sensors/test_files.hpp"
#include "dvs/core/recording/calibration.hpp"
#include "dvs/core/sensors/axis_map.hpp"

namespace dvs::core {
namespace {

using testing::expect_format_error;
using testing::TempDir;

TEST(Calibration, RoundTripsAndRefusesWhatIsNotARotation) {
  Calibration c;
  c.source = "a test, with a comma";
  c.axis_map = camera_map_from_orientation("XYZ");
  c.time_offset_ns = -1234567;
  c.readout_ns = 29'830'503;
  c.readout_direction = 1;
  c.intrinsics = Intrinsics{600.5, 601.25, 400, 300, 800, 600};
  c.frame_index_offset = -1;
  c.residual_px = 1.5665;
  const Calibration back = parse_calibration_text(format_calibration(c), "c.calib.txt");
  EXPECT_EQ(back.source, c.source);
  EXPECT_EQ(*back.axis_map, *c.axis_map);
  EXPECT_EQ(*back.time_offset_ns, -1234567);
  EXPECT_EQ(*back.readout_ns, 29'830'503);
  EXPECT_EQ(*back.readout_direction, 1);
  EXPECT_EQ(back.intrinsics->fy, 601.25);
  EXPECT_EQ(*back.frame_index_offset, -1);
  // Any rotation, not only a signed permutation, survives as a matrix.
  Calibration tilted;
  tilted.axis_map = (Eigen::Matrix3d() << 1, 0, 0, 0, 0.6, -0.8, 0, 0.8, 0.6).finished();
  EXPECT_LT(
      (*parse_calibration_text(format_calibration(tilted), "t").axis_map - *tilted.axis_map).norm(),
      1e-15);

  const std::string m = "dvs-calibration,1\n";
  const auto bad = [&](const std::string& text, std::size_t line, const std::string& what) {
    SCOPED_TRACE(text);
    expect_format_error([&] { parse_calibration_text(text, "x.calib.txt"); }, line, what);
  };
  bad("dvs-sensors,1\n", 1, "dvs-calibration,1");
  bad(m + "orientation,YXZ\n", 2, "proper rotation");  // a reflection: a sign is wrong
  bad(m + "axis_map,1,0,0,0,1,0,0,0,2\n", 2, "proper rotation");
  bad(m + "axis_map,1e200,-1e200,0,0,1,0,0,0,1\n", 2, "proper rotation");  // overflows to NaN
  bad(m + "orientation,XYZ\norientation,XYZ\n", 3, "each key once");
  bad(m + "orientation,XYZ\naxis_map,1,0,0,0,1,0,0,0,1\n", 3, "not both");
  bad(m + "readout_ns,-5\n", 2, "0..1e9");
  bad(m + "readout_direction,2\n", 2, "top to bottom");
  bad(m + "intrinsics,0,1,2,3,4,5\n", 2, "focal lengths within");
  bad(m + "intrinsics,1e300,1,2,3,4,5\n", 2, "focal lengths within");
  bad(m + "focal,500\n", 2, "a key");
  bad("", 0, "dvs-calibration,1");
}

// A phone-capture folder as the real one is laid out: gyro.txt (wx,wy,wz,t s), framestamp.txt,
// frames/ with numbered images (the loader only lists them).
std::string phone_folder(const TempDir& dir, bool with_calibration) {
  std::string gyro;
  for (int i = 0; i <= 400; ++i) {
    gyro += "0.1,0.2,0.3," + std::to_string(100.0 + i * 0.005) + "\n";
  }
  dir.write("gyro.txt", gyro);
  std::string stamps;
  for (int k = 0; k < 40; ++k) {
    stamps += std::to_string(100.0 + k / 30.0) + "\n";
  }
  dir.write("framestamp.txt", stamps);
  std::filesystem::create_directories(dir.file("frames"));
  for (int n = 5; n <= 9; ++n) {
    dir.write("frames/RE_frame-" + std::to_string(n) + ".jpg", "not decoded here");
  }
  if (with_calibration) {
    dir.write("dvs.calib.txt",
              "dvs-calibration,1\norientation,XYZ\ntime_offset_ns,2000000\nreadout_ns,25000000\n"
              "frame_index_offset,-1\n");
  }
  return dir.str();
}

TEST(Recording, PhoneCaptureTakesEverythingFromItsCalibration) {
  TempDir dir;
  const Recording r = open_recording(phone_folder(dir, true));
  EXPECT_EQ(r.format, RecordingFormat::kPhoneCapture);
  EXPECT_EQ(r.calibration_path, dir.file("dvs.calib.txt"));
  EXPECT_EQ(r.axis_source, "calibration");
  // XYZ for a landscape phone: camera = (-wy, -wx, -wz).
  EXPECT_EQ(r.log.gyro[0].omega, Eigen::Vector3d(-0.2, -0.1, -0.3));
  EXPECT_EQ(r.log.gyro[0].t_ns, 100'000'000'000 + 2'000'000);
  ASSERT_EQ(r.frame_images.size(), 5u);
  ASSERT_EQ(r.log.frames.size(), 5u);
  EXPECT_EQ(r.frame_numbers.front(), 5);
  EXPECT_EQ(r.frame_table.size(), 40u);
  // Image 5 is 0-based row 4 (frame_index_offset -1), read out in 25 ms.
  EXPECT_EQ(r.log.frames[0].t_start_ns, r.frame_table[4].t_start_ns);
  EXPECT_EQ(r.log.frames[0].readout_ns, 25'000'000);
  EXPECT_EQ(r.intrinsics_source, "log");
}

TEST(Recording, PhoneCaptureWithoutCalibrationSaysWhatItAssumed) {
  TempDir dir;
  const Recording r = open_recording(phone_folder(dir, false));
  EXPECT_TRUE(r.calibration_path.empty());
  ASSERT_GE(r.warnings.size(), 2u);
  EXPECT_NE(r.warnings[0].find("identity assumed"), std::string::npos) << r.warnings[0];
  RecordingHints h;
  h.find_calibration = false;
  h.axis_map = camera_map_from_orientation("XYZ");
  h.time_offset_ns = 5;
  EXPECT_EQ(open_recording(phone_folder(dir, true), h).log.gyro[0].t_ns, 100'000'000'005);
}

std::string gcsv_text(int direction) {
  return "GYROFLOW IMU LOG\nversion,1.3\norientation,yxz\nframe_readout_time,20\n"
         "frame_readout_direction," +
         std::to_string(direction) + "\nlensprofile,gopro_wide.json\nt,gx,gy,gz\n0,0,0.1,0\n" +
         "10,0,0.1,0\n20,0,0.1,0\n";
}

TEST(Recording, GcsvFramesComeFromTheVideoAndReadoutDirectionIsHonoured) {
  TempDir dir;
  const std::string path = dir.write("clip.gcsv", gcsv_text(0));
  RecordingHints h;
  h.video_frame_times_ns = {0, 33'000'000, 70'000'000};  // a variable frame rate
  h.video_width = 1920;
  h.video_height = 1080;
  const Recording r = open_recording(path, h);
  ASSERT_EQ(r.log.frames.size(), 3u);
  EXPECT_EQ(r.log.frames[2].t_start_ns, 70'000'000);
  EXPECT_EQ(r.log.frames[2].readout_ns, 20'000'000);
  EXPECT_EQ(r.lens_profile, "gopro_wide.json");
  EXPECT_EQ(r.intrinsics_source, "default (width / 1.27)");
  EXPECT_NEAR(r.log.intrinsics->fx, 1511.8, 1e-9);
  EXPECT_FALSE(r.warnings.empty());

  // Bottom to top: row 0 is read last, 20 ms after the frame's first (bottom) row.
  const Recording up = open_recording(dir.write("up.gcsv", gcsv_text(1)), h);
  EXPECT_EQ(up.log.frames[1].t_start_ns, 33'000'000 + 20'000'000);
  EXPECT_EQ(up.log.frames[1].readout_ns, -20'000'000);
  EXPECT_EQ(up.log.frames[1].centre_ns(), r.log.frames[1].centre_ns());

  h.focal_px = 1000.0;
  EXPECT_EQ(open_recording(path, h).intrinsics_source, "--focal");
  h.focal_px.reset();
  h.fov_deg = 90.0;
  EXPECT_NEAR(open_recording(path, h).log.intrinsics->fx, 960.0, 1e-9);

  RecordingHints no_video;
  try {
    open_recording(path, no_video);
    FAIL() << "a .gcsv without frame times must be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("video's timestamps"), std::string::npos) << e.what();
  }
}

TEST(Recording, AVideoWithNothingBesideItSaysWhatWasLookedFor) {
  TempDir dir;
  const std::string video = dir.write("holiday.mp4", "not a real video");
  try {
    open_recording(video);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("holiday.gcsv"), std::string::npos) << what;
    EXPECT_NE(what.find("holiday.sensors.csv"), std::string::npos) << what;
  }
  // With the log beside it, the video's log is found.
  dir.write("holiday.gcsv", gcsv_text(0));
  RecordingHints h;
  h.video_frame_times_ns = {0};
  h.video_width = 640;
  h.video_height = 360;
  const Recording r = open_recording(video, h);
  EXPECT_EQ(r.sensor_path, dir.file("holiday.gcsv"));
  EXPECT_EQ(r.video_path, video);
  EXPECT_EQ(detect_format(video), RecordingFormat::kAuto);
  EXPECT_EQ(detect_format(dir.file("holiday.gcsv")), RecordingFormat::kGcsv);
  EXPECT_THROW(open_recording(dir.file("missing.mp4")), std::runtime_error);
}

}  // namespace
}  // namespace dvs::core
