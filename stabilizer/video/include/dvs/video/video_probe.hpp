#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace dvs::video {

struct VideoInfo {
  int width = 0;
  int height = 0;
  double fps = 0.0;
  // As the container reports it; some containers only estimate it.
  long frame_count = 0;
  std::string codec;  // FourCC, e.g. "mp4v"
};

class VideoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Opens a video file and reads its stream properties. Throws VideoError naming the file when it
// does not exist, cannot be decoded, or reports no usable size.
VideoInfo probe_video(const std::filesystem::path& path);

}  // namespace dvs::video
