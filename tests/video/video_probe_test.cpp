#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "dvs/video/video_probe.hpp"

namespace dvs::video {
namespace {

std::filesystem::path temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("dvs_video_probe_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

TEST(VideoProbe, ReportsSizeFrameCountAndCodecOfAWrittenClip) {
  const auto path = temp_path("clip.mp4");
  {
    cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30.0,
                           cv::Size(64, 48));
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 10; ++i) {
      writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(i * 20, 100, 200)));
    }
  }
  const VideoInfo info = probe_video(path);
  EXPECT_EQ(info.width, 64);
  EXPECT_EQ(info.height, 48);
  EXPECT_NEAR(info.fps, 30.0, 1e-6);
  EXPECT_EQ(info.frame_count, 10);
  EXPECT_EQ(info.codec, "mp4v");
  std::filesystem::remove(path);
}

TEST(VideoProbe, MissingFileNamesThePath) {
  try {
    probe_video("/nonexistent/dir/video.mp4");
    FAIL() << "expected VideoError";
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/video.mp4"), std::string::npos);
  }
}

TEST(VideoProbe, GarbageFileIsRefused) {
  const auto path = temp_path("garbage.mp4");
  std::ofstream(path) << "this is not a video";
  EXPECT_THROW(probe_video(path), VideoError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace dvs::video
