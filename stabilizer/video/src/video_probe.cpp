#include "dvs/video/video_probe.hpp"

#include <opencv2/videoio.hpp>

namespace dvs::video {

namespace {
std::string fourcc_to_string(double value) {
  const auto code = static_cast<unsigned>(value);
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((code >> (8 * i)) & 0xff);
    s += (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}
}  // namespace

VideoInfo probe_video(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw VideoError(path.string() + ": no such video file");
  }
  cv::VideoCapture cap(path.string(), cv::CAP_FFMPEG);
  if (!cap.isOpened()) {
    throw VideoError(path.string() + ": cannot be opened as a video (not a format FFmpeg decodes)");
  }
  VideoInfo info;
  info.width = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
  info.height = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  info.fps = cap.get(cv::CAP_PROP_FPS);
  info.frame_count = static_cast<long>(cap.get(cv::CAP_PROP_FRAME_COUNT));
  info.codec = fourcc_to_string(cap.get(cv::CAP_PROP_FOURCC));
  if (info.width <= 0 || info.height <= 0) {
    throw VideoError(path.string() + ": video stream reports no frame size");
  }
  return info;
}

}  // namespace dvs::video
