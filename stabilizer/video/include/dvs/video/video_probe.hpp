#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace dvs::video {

struct VideoInfo {
  // The stored (coded) frame size: frames are decoded as stored, never auto-rotated, so that
  // they keep the camera sensor's orientation that the gyro axes refer to.
  int width = 0;
  int height = 0;
  double fps = 0.0;  // average frame rate (variable-rate clips: frames / duration)
  // As the container reports it (nb_frames), else estimated from duration x fps.
  long frame_count = 0;
  bool frame_count_stored = false;  // nb_frames (exact), not the estimate
  std::string codec;        // FourCC / codec tag when the container has one ("mp4v", "avc1")
  std::string codec_name;   // FFmpeg's decoder name ("mpeg4", "h264", "hevc")
  std::string pix_fmt;      // decoder pixel format ("yuv420p", "yuv420p10le")
  int bit_depth = 8;        // bits per luma sample
  bool full_range = false;  // full-range (JPEG) YUV, e.g. yuvj420p from phones
  int color_space = 2;      // FFmpeg's AVColorSpace of the stream (2: unspecified)
  // Clockwise rotation (0, 90, 180, 270) a player applies to show the frames upright (the
  // display matrix / "rotate" tag of phone clips). dvs keeps it: the output carries the same tag.
  int rotation_deg = 0;
  double duration_s = 0.0;  // of the video stream
  int audio_streams = 0;
  int other_streams = 0;  // subtitles, data, attachments
};

class VideoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Opens a video file and reads its stream properties. Throws VideoError naming the file when it
// does not exist, cannot be decoded, or reports no usable size.
VideoInfo probe_video(const std::filesystem::path& path);

}  // namespace dvs::video
