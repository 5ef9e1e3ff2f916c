// open_recording brings a log to the video's frame size: its intrinsics and its OIS offsets
// (pixels of the frame the intrinsics describe) together, and its sensor times onto the frame
// clock (SensorLog::scaled_to, SensorLog::shifted_by).

#include "dvs/core/recording/recording.hpp"

#include <gtest/gtest.h>

#include <string>

#include "../sensors/test_files.hpp"

namespace dvs::core {
namespace {

using testing::TempDir;

// A dvs-sensors log whose intrinsics are for 1280 x 720, with an OIS track.
std::string log_for_1280x720() {
  std::string text = "dvs-sensors,1\nintrinsics,1000,1002,640,360,1280,720\n";
  for (int k = 0; k < 30; ++k) {
    text += "frame," + std::to_string(100'000'000 + k * 33'333'333) + ",0,20000000\n";
  }
  for (int i = 0; i <= 500; ++i) {
    text += "gyro," + std::to_string(i * 2'500'000) + ",0.01,0.02,-0.01\n";
  }
  for (int i = 0; i <= 100; ++i) {
    text += "ois," + std::to_string(i * 12'500'000) + ",4," + std::to_string(-2.0 - i) + "\n";
  }
  return text;
}

TEST(RecordingScale, OisOffsetsScaleWithTheIntrinsicsToTheVideo) {
  TempDir dir;
  const std::string path = dir.write("clip.sensors.csv", log_for_1280x720());
  RecordingHints h;
  h.find_calibration = false;
  h.video_width = 640;  // half the log's frame
  h.video_height = 360;
  const Recording r = open_recording(path, h);
  ASSERT_TRUE(r.log.intrinsics);
  EXPECT_EQ(r.intrinsics_source, "log");
  EXPECT_EQ(r.log.intrinsics->width, 640);
  EXPECT_DOUBLE_EQ(r.log.intrinsics->fx, 500.0);
  EXPECT_DOUBLE_EQ(r.log.intrinsics->fy, 501.0);
  EXPECT_DOUBLE_EQ(r.log.intrinsics->cx, 320.0);
  ASSERT_EQ(r.log.ois.size(), 101u);
  for (std::size_t i = 0; i < r.log.ois.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_DOUBLE_EQ(r.log.ois[i].ox, 2.0);  // 4 px of the 1280 frame
    EXPECT_DOUBLE_EQ(r.log.ois[i].oy, (-2.0 - double(i)) / 2.0);
  }
  // A focal length given for the video replaces the intrinsics; the OIS is still the log's,
  // brought to the video.
  h.focal_px = 700.0;
  const Recording f = open_recording(path, h);
  EXPECT_DOUBLE_EQ(f.log.intrinsics->fx, 700.0);
  EXPECT_DOUBLE_EQ(f.log.ois[10].ox, 2.0);
  EXPECT_DOUBLE_EQ(f.log.ois[10].oy, -6.0);
}

TEST(RecordingScale, TheTimeOffsetMovesGyroAndOisButNotTheFrames) {
  TempDir dir;
  const std::string path = dir.write("clip.sensors.csv", log_for_1280x720());
  RecordingHints h;
  h.find_calibration = false;
  h.time_offset_ns = -7;
  const Recording r = open_recording(path, h);
  EXPECT_EQ(r.log.gyro[1].t_ns, 2'500'000 - 7);
  EXPECT_EQ(r.log.ois[1].t_ns, 12'500'000 - 7);
  EXPECT_EQ(r.log.frames[0].t_start_ns, 100'000'000);
  EXPECT_DOUBLE_EQ(r.log.ois[1].ox, 4.0);  // no video size: the log's own frame
}

}  // namespace
}  // namespace dvs::core
