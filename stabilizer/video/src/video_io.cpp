#include "dvs/video/video_io.hpp"

#include <algorithm>
#include <cctype>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace dvs::video {

VideoReader::VideoReader(const std::filesystem::path& path)
    : path_(path), info_(probe_video(path)) {
  cap_ = std::make_unique<cv::VideoCapture>(path.string(), cv::CAP_FFMPEG);
  if (!cap_->isOpened()) {
    throw VideoError(path.string() + ": cannot be opened as a video");
  }
}

VideoReader::~VideoReader() = default;

bool VideoReader::read(cv::Mat& bgr) {
  if (!cap_->read(bgr) || bgr.empty()) {
    return false;
  }
  if (bgr.type() != CV_8UC3) {
    throw VideoError(path_.string() + ": frame " + std::to_string(next_index_) +
                     " is not 8-bit 3-channel after decoding");
  }
  ++next_index_;
  return true;
}

Codec parse_codec(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "mp4v" || lower == "mpeg4") {
    return Codec::kMp4v;
  }
  if (lower == "h264" || lower == "avc1" || lower == "x264") {
    return Codec::kH264;
  }
  throw std::invalid_argument("unknown codec '" + name + "' (expected mp4v or h264)");
}

namespace {
std::filesystem::path temporary_name(const std::filesystem::path& path) {
  std::filesystem::path temp = path;
  temp.replace_filename(path.stem().string() + ".partial" + path.extension().string());
  return temp;
}
}  // namespace

VideoWriter::VideoWriter(const std::filesystem::path& path, cv::Size size, double fps, Codec codec)
    : path_(path), temp_path_(temporary_name(path)), size_(size) {
  if (size.width <= 0 || size.height <= 0) {
    throw VideoError(path.string() + ": cannot write a video of size " +
                     std::to_string(size.width) + "x" + std::to_string(size.height));
  }
  if (!(fps > 0.0)) {
    throw VideoError(path.string() + ": frame rate must be positive, got " + std::to_string(fps));
  }
  const auto parent = path.parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
    throw VideoError(path.string() + ": folder " + parent.string() + " does not exist");
  }
  writer_ = std::make_unique<cv::VideoWriter>();
  const std::vector<std::string> list = codec == Codec::kMp4v
                                            ? std::vector<std::string>{"mp4v"}
                                            : std::vector<std::string>{"avc1", "X264", "H264"};
  for (const std::string& code : list) {
    const int fourcc = cv::VideoWriter::fourcc(code[0], code[1], code[2], code[3]);
    if (writer_->open(temp_path_.string(), cv::CAP_FFMPEG, fourcc, fps, size, true) &&
        writer_->isOpened()) {
      fourcc_ = code;
      return;
    }
  }
  std::filesystem::remove(temp_path_, ec);
  throw VideoError(path.string() + ": no encoder available for codec " +
                   (codec == Codec::kMp4v ? std::string("mp4v") : std::string("h264")));
}

VideoWriter::~VideoWriter() {
  if (!closed_) {
    writer_->release();
    std::error_code ec;
    std::filesystem::remove(temp_path_, ec);
  }
}

void VideoWriter::write(const cv::Mat& bgr) {
  if (closed_) {
    throw VideoError(path_.string() + ": write after close");
  }
  if (bgr.size() != size_ || bgr.type() != CV_8UC3) {
    throw VideoError(path_.string() + ": frame " + std::to_string(frames_written_) + " is " +
                     std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " type " +
                     std::to_string(bgr.type()) + ", expected " + std::to_string(size_.width) +
                     "x" + std::to_string(size_.height) + " 8-bit BGR");
  }
  writer_->write(bgr);
  ++frames_written_;
}

void VideoWriter::close() {
  if (closed_) {
    return;
  }
  writer_->release();
  closed_ = true;
  std::error_code ec;
  if (frames_written_ == 0 || !std::filesystem::is_regular_file(temp_path_, ec) ||
      std::filesystem::file_size(temp_path_, ec) == 0) {
    std::filesystem::remove(temp_path_, ec);
    throw VideoError(path_.string() + ": the encoder produced no output (" +
                     std::to_string(frames_written_) + " frames written)");
  }
  std::filesystem::rename(temp_path_, path_, ec);
  if (ec) {
    throw VideoError(path_.string() + ": cannot rename " + temp_path_.string() + ": " +
                     ec.message());
  }
}

}  // namespace dvs::video
