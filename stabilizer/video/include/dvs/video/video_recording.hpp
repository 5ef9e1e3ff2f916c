#pragma once

#include <string>

#include "dvs/core/recording/recording.hpp"
#include "dvs/video/video_io.hpp"
#include "dvs/video/video_timestamps.hpp"

namespace dvs::video {

// A recording with its frames: core::open_recording fed with what only the video layer can read
// (the video's size and per-frame timestamps), and the source to decode the frames from. The one
// call every tool makes to read a capture.
struct VideoRecording {
  core::Recording recording;
  VideoSource source;  // the video file or the image files; empty when the recording has neither
  VideoInfo info;      // of the source (for images: the first image's size, the frames' rate)
  // How reading the video's packets ended (packets -1: not read here, the caller gave the times).
  DemuxEnd demuxed{-1, {}};
  bool has_frames() const { return !source.video.empty() || source.is_images(); }
};

// "FILE: the video is short or damaged: the container reports N frames, the file holds M
// (FFmpeg: REASON)" when a truncated file ends before the frames its header counts, else empty.
// A frame count the container stores (nb_frames) must be met exactly; one estimated from the
// duration may be one frame over (rounding).
std::string describe_short_video(const VideoRecording& r);

// `path`: a video (its log found beside it or named in hints.sensors), a sensor file with a video
// beside it, or a recording folder (paper layout with its .mp4, phone capture with frames/).
// Hints the caller set (focal, calibration, ...) are kept; video size and frame times are filled
// in. Throws VideoError / std::runtime_error naming the file.
VideoRecording open_video_recording(const std::string& path, core::RecordingHints hints = {});

}  // namespace dvs::video
