#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "dvs/video/video_probe.hpp"

namespace cv {
class VideoCapture;
class VideoWriter;
}  // namespace cv

namespace dvs::video {

// Sequential frame reader over cv::VideoCapture (FFmpeg backend). Throws VideoError naming the
// file when it cannot be opened.
class VideoReader {
 public:
  explicit VideoReader(const std::filesystem::path& path);
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  const VideoInfo& info() const { return info_; }
  const std::filesystem::path& path() const { return path_; }
  // Reads the next frame as 8-bit BGR; false at the end of the stream.
  bool read(cv::Mat& bgr);
  // Index of the next frame read() returns.
  long next_index() const { return next_index_; }

 private:
  std::filesystem::path path_;
  std::unique_ptr<cv::VideoCapture> cap_;
  VideoInfo info_;
  long next_index_ = 0;
};

enum class Codec {
  kMp4v,  // MPEG-4 part 2: always available with OpenCV's FFmpeg backend
  kH264,  // avc1 / x264 when the FFmpeg build has an encoder for it
};

// Parses "mp4v", "h264", "avc1" or "x264" (case-insensitive); throws std::invalid_argument.
Codec parse_codec(const std::string& name);

// Writes a video to a temporary name beside the target ("<name>.partial<ext>") and renames it to
// the target only when close() succeeds, so that an interrupted run never leaves a truncated file
// under the final name. The destructor without close() removes the temporary file.
class VideoWriter {
 public:
  VideoWriter(const std::filesystem::path& path, cv::Size size, double fps,
              Codec codec = Codec::kMp4v);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Appends an 8-bit BGR frame of exactly the size given at construction (else VideoError).
  void write(const cv::Mat& bgr);
  // Finishes the stream and renames the temporary file to the target. Throws VideoError when the
  // encoder produced nothing or the rename fails.
  void close();

  const std::filesystem::path& temporary_path() const { return temp_path_; }
  long frames_written() const { return frames_written_; }
  // The FourCC the encoder was opened with (for H.264 this may be "avc1" or "X264").
  const std::string& fourcc() const { return fourcc_; }

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  std::unique_ptr<cv::VideoWriter> writer_;
  cv::Size size_;
  long frames_written_ = 0;
  std::string fourcc_;
  bool closed_ = false;
};

}  // namespace dvs::video
