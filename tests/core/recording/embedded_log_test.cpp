// open_recording's container-telemetry reader list (embedded_log.hpp) with a reader made here,
// so the registry's rules hold without libav (and on the bare-board build): sidecars win, the
// reader's axis map applies unless a calibration or option says otherwise, frames come from the
// video's timestamps, in-camera stabilization is refused unless accepted, and with no log at all
// the error names what was looked for and the ways to get one.
#include <gtest/gtest.h>

#include "dvs/core/recording/recording.hpp"
#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sensors/sensor_error.hpp"
// clang-format off
#include "../sensors/test_files.hpp"  // uses SensorFormatError without including it
// clang-format on

namespace dvs::core {
namespace {

using testing::TempDir;

class FakeReader final : public EmbeddedLogReader {
 public:
  explicit FakeReader(bool stabilized) : stabilized_(stabilized) {}
  std::string name() const override { return "Fake telemetry"; }
  std::optional<EmbeddedLog> read(const std::string& video) const override {
    if (video.find("plain") != std::string::npos) {
      return std::nullopt;  // a video without this reader's telemetry
    }
    EmbeddedLog e;
    e.format = "fake";
    for (int i = 0; i <= 100; ++i) {
      e.log.gyro.push_back({i * 5'000'000LL, Eigen::Vector3d(1.0, 2.0, 3.0)});  // stored columns
    }
    e.camera_from_file = camera_map_from_orientation("XYZ");
    e.axis_source = "fake table";
    e.readout_ns = 8'000'000;
    e.in_camera_stabilized = stabilized_;
    e.in_camera_evidence = "fake EIS flag";
    e.how_to_avoid = "turn off FakeSmooth";
    return e;
  }

 private:
  bool stabilized_;
};

RecordingHints hints(bool stabilized) {
  RecordingHints h;
  h.embedded_readers = {std::make_shared<FakeReader>(stabilized)};
  h.video_frame_times_ns = {0, 33'000'000, 66'000'000};
  h.video_width = 640;
  h.video_height = 480;
  return h;
}

std::string touch(const TempDir& dir, const std::string& name) {
  return dir.write(name, "not really a video");
}

TEST(EmbeddedLog, ReadFromTheVideoWithTheReadersAxisMapAndTheVideosFrames) {
  TempDir dir;
  const std::string video = touch(dir, "GX010001.MP4");
  const Recording r = open_recording(video, hints(false));
  EXPECT_EQ(r.format, RecordingFormat::kEmbedded);
  EXPECT_EQ(r.metadata.at("format"), "fake");
  EXPECT_EQ(r.axis_source, "fake table");
  ASSERT_EQ(r.log.frames.size(), 3u);
  EXPECT_EQ(r.log.frames[1].t_start_ns, 33'000'000);
  EXPECT_EQ(r.log.frames[1].readout_ns, 8'000'000);
  const Eigen::Vector3d want = camera_map_from_orientation("XYZ") * Eigen::Vector3d(1, 2, 3);
  EXPECT_TRUE(r.log.gyro[0].omega.isApprox(want));
}

TEST(EmbeddedLog, CalibrationAndOptionsOverrideTheReader) {
  TempDir dir;
  const std::string video = touch(dir, "clip.mp4");
  dir.write("clip.calib.txt",
            "dvs-calibration,1\norientation,yxz\ntime_offset_ns,1000\nreadout_ns,5000000\n");
  const Recording r = open_recording(video, hints(false));
  EXPECT_EQ(r.axis_source, "calibration");
  EXPECT_TRUE(r.log.gyro[0].omega.isApprox(Eigen::Vector3d(1, 2, 3)));  // yxz = as stored
  EXPECT_EQ(r.log.gyro[0].t_ns, 1000);
  EXPECT_EQ(r.log.frames[0].readout_ns, 5'000'000);
}

TEST(EmbeddedLog, ASidecarBesideTheVideoWins) {
  TempDir dir;
  const std::string video = touch(dir, "clip.mp4");
  dir.write("clip.gcsv",
            "GYROFLOW IMU LOG\nversion,1.3\norientation,yxz\nt,gx,gy,gz\n0,0,0,0\n200,0,0,0\n");
  EXPECT_EQ(open_recording(video, hints(false)).format, RecordingFormat::kGcsv);
}

TEST(EmbeddedLog, InCameraStabilizedIsRefusedWithWhatToTurnOffUnlessAccepted) {
  TempDir dir;
  const std::string video = touch(dir, "clip.mp4");
  try {
    open_recording(video, hints(true));
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("fake EIS flag"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("turn off FakeSmooth"), std::string::npos) << e.what();
  }
  RecordingHints h = hints(true);
  h.in_camera_stabilization = InCameraStabilization::kAccept;
  const Recording r = open_recording(video, h);
  EXPECT_TRUE(r.in_camera_stabilized);
  ASSERT_FALSE(r.warnings.empty());
}

TEST(EmbeddedLog, NoLogAnywhereNamesTheWaysToGetOne) {
  TempDir dir;
  const std::string video = touch(dir, "plain.mp4");
  try {
    open_recording(video, hints(false));
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    for (const char* part : {"plain.gcsv", "Fake telemetry", "GoPro", "Gyroflow", "dvs_sync"}) {
      EXPECT_NE(m.find(part), std::string::npos) << part << " missing from: " << m;
    }
  }
}

}  // namespace
}  // namespace dvs::core
