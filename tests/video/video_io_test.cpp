#include <gtest/gtest.h>

#include <filesystem>

#include "dvs/video/video_io.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

TEST(VideoWriter, WritesUnderATemporaryNameAndRenamesOnClose) {
  const auto dir = testing::scratch("video_io");
  const auto target = dir / "clip.mp4";
  {
    VideoWriter w(target, {64, 48}, 25.0);
    // A unique hidden name in the target's folder, with the target's extension.
    EXPECT_EQ(w.temporary_path().parent_path(), dir);
    EXPECT_EQ(w.temporary_path().filename().string().rfind(".clip.dvs-", 0), 0u);
    EXPECT_EQ(w.temporary_path().extension(), ".mp4");
    for (int i = 0; i < 8; ++i) {
      w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(30 * i, 90, 160)));
    }
    EXPECT_FALSE(std::filesystem::exists(target));
    EXPECT_TRUE(std::filesystem::exists(w.temporary_path()));
    w.close();
    EXPECT_TRUE(std::filesystem::exists(target));
    EXPECT_FALSE(std::filesystem::exists(w.temporary_path()));
    EXPECT_EQ(w.frames_written(), 8);
  }
  VideoReader r(target);
  EXPECT_EQ(r.info().width, 64);
  EXPECT_EQ(r.info().height, 48);
  cv::Mat f;
  int n = 0;
  while (r.read(f)) {
    // mp4v is lossy, but a flat colour survives it closely.
    const cv::Scalar m = cv::mean(f);
    EXPECT_NEAR(m[0], 30 * n, 6.0) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, 8);
  std::filesystem::remove_all(dir);
}

TEST(VideoWriter, AbandonedWriterLeavesNoFile) {
  const auto dir = testing::scratch("video_io_abandon");
  const auto target = dir / "clip.mp4";
  std::filesystem::path temp;
  {
    VideoWriter w(target, {32, 32}, 30.0);
    temp = w.temporary_path();
    w.write(cv::Mat(32, 32, CV_8UC3, cv::Scalar::all(128)));
  }
  EXPECT_FALSE(std::filesystem::exists(target));
  EXPECT_FALSE(std::filesystem::exists(temp));
  std::filesystem::remove_all(dir);
}

TEST(VideoWriter, RejectsWrongFrameSizeAndEmptyStreams) {
  const auto dir = testing::scratch("video_io_bad");
  VideoWriter w(dir / "a.mp4", {32, 32}, 30.0);
  EXPECT_THROW(w.write(cv::Mat(16, 32, CV_8UC3)), VideoError);
  EXPECT_THROW(w.write(cv::Mat(32, 32, CV_8UC1)), VideoError);
  EXPECT_THROW(w.close(), VideoError);  // nothing was written
  EXPECT_FALSE(std::filesystem::exists(dir / "a.mp4"));
  // The output rules (dvs/core/io/output_file.hpp) refuse a missing folder.
  EXPECT_THROW(VideoWriter(dir / "missing" / "b.mp4", {32, 32}, 30.0), core::OutputError);
  EXPECT_THROW(VideoWriter(dir / "c.mp4", {0, 32}, 30.0), VideoError);
  EXPECT_THROW(VideoWriter(dir / "d.mp4", {32, 32}, 0.0), VideoError);
  std::filesystem::remove_all(dir);
}

TEST(VideoWriter, H264WhenTheBuildHasIt) {
  const auto dir = testing::scratch("video_io_h264");
  try {
    VideoWriter w(dir / "h.mp4", {64, 64}, 30.0, Codec::kH264);
    w.write(cv::Mat(64, 64, CV_8UC3, cv::Scalar::all(100)));
    w.close();
    EXPECT_TRUE(std::filesystem::exists(dir / "h.mp4"));
  } catch (const VideoError& e) {
    // Not every OpenCV/FFmpeg build has an H.264 encoder; the error must say which codec.
    EXPECT_NE(std::string(e.what()).find("h264"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(VideoIo, CodecNamesParse) {
  EXPECT_EQ(parse_codec("MP4V"), Codec::kMp4v);
  EXPECT_EQ(parse_codec("x264"), Codec::kH264);
  EXPECT_EQ(parse_codec("avc1"), Codec::kH264);
  EXPECT_THROW(parse_codec("vp9"), std::invalid_argument);
}

TEST(VideoReader, MissingFileNamesThePath) {
  try {
    VideoReader r("/nonexistent/x.mp4");
    FAIL();
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.mp4"), std::string::npos);
  }
}

}  // namespace
}  // namespace dvs::video
