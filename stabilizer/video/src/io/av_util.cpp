#include "av_util.hpp"

#include <cerrno>
#include <mutex>
#include <system_error>

namespace dvs::video::av {

void quiet_logs() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_level(AV_LOG_FATAL); });
}

InputFormat open_input(const std::filesystem::path& path) {
  quiet_logs();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw VideoError(path.string() + ": no such video file");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw VideoError(path.string() + ": is a folder, not a video file");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    // FFmpeg would wait on a FIFO for ever and read a device (/dev/zero) without end.
    throw VideoError(path.string() +
                     ": not a regular file (a device, FIFO or socket), expected a video file");
  }
  AVFormatContext* raw = nullptr;
  const int err = avformat_open_input(&raw, path.c_str(), nullptr, nullptr);
  if (err < 0) {
    if (err == AVERROR(EACCES)) {
      throw VideoError(path.string() + ": permission denied");
    }
    throw VideoError(path.string() + ": cannot be opened as a video (" + error_string(err) + ")");
  }
  InputFormat f(raw);
  // FFmpeg's probe hands any text to its tty demuxer (rendered as a picture of the characters)
  // and a lone image to an image demuxer: neither is a video that was asked for.
  const std::string demuxer = raw->iformat->name;
  if (demuxer == "tty" || demuxer.rfind("image2", 0) == 0 ||
      (demuxer.size() > 5 && demuxer.compare(demuxer.size() - 5, 5, "_pipe") == 0)) {
    throw VideoError(path.string() + ": not a video: FFmpeg reads it as " +
                     (demuxer == "tty" ? std::string("text") : "an image (" + demuxer + ")") +
                     "; expected a video file (.mp4, .mov, .mkv, ...)");
  }
  const int info = avformat_find_stream_info(f.get(), nullptr);
  if (info < 0) {
    throw VideoError(path.string() + ": cannot read the stream info (" + error_string(info) + ")");
  }
  return f;
}

int video_stream_index(AVFormatContext* f, const std::filesystem::path& path) {
  const int s = av_find_best_stream(f, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (s < 0) {
    throw VideoError(path.string() + ": holds no video stream");
  }
  return s;
}

int rotation_deg(const AVStream* s) {
  const std::uint8_t* m = av_stream_get_side_data(s, AV_PKT_DATA_DISPLAYMATRIX, nullptr);
  if (!m) {
    return 0;
  }
  // av_display_rotation_get is counter-clockwise; the "rotate" tag is clockwise.
  const double ccw = av_display_rotation_get(reinterpret_cast<const std::int32_t*>(m));
  if (std::isnan(ccw)) {
    return 0;
  }
  long cw = std::lround(-ccw);
  cw = ((cw % 360) + 360) % 360;
  return static_cast<int>(cw);
}

}  // namespace dvs::video::av
