#include "dvs/video/video_recording.hpp"

#include <algorithm>
#include <filesystem>

#include "dvs/core/sensors/paper_dataset.hpp"
#include "dvs/video/embedded_readers.hpp"
#include "dvs/video/video_timestamps.hpp"
#include "image_codec.hpp"

namespace dvs::video {
namespace {

namespace fs = std::filesystem;

// The video a recording's frames come from, before the log is read (a .gcsv needs its times):
// found the way core::open_recording finds it.
std::string find_video(const std::string& path) {
  switch (core::detect_format(path)) {
    case core::RecordingFormat::kAuto:
      return fs::is_directory(path) ? std::string() : path;  // the path is the video
    case core::RecordingFormat::kGcsv:
    case core::RecordingFormat::kPlainCsv:
      return core::video_beside(path);
    case core::RecordingFormat::kPaperDataset:
      return core::paper_dataset_video(path);
    case core::RecordingFormat::kPhoneCapture:
    case core::RecordingFormat::kEmbedded:  // never sniffed: the path is a video, handled above
      break;                                // image files, listed by the loader
  }
  return {};
}

}  // namespace

VideoRecording open_video_recording(const std::string& path, core::RecordingHints hints) {
  VideoRecording out;
  if (hints.embedded_readers.empty()) {
    hints.embedded_readers = embedded_log_readers();
  }
  const std::string video = find_video(path);
  if (!video.empty()) {
    out.info = probe_video(video);
    hints.video_width = out.info.width;
    hints.video_height = out.info.height;
    if (hints.video_frame_times_ns.empty()) {
      hints.video_frame_times_ns = read_frame_times_ns(video, &out.demuxed);
    }
    out.source = VideoSource(fs::path(video));
  }
  out.recording = core::open_recording(path, hints);
  const core::Recording& r = out.recording;
  if (!r.frame_images.empty()) {
    std::vector<fs::path> files(r.frame_images.begin(), r.frame_images.end());
    const auto& fr = r.log.frames;
    double fps = 30.0;
    if (fr.size() > 1) {
      fps = 1e9 * static_cast<double>(fr.size() - 1) /
            static_cast<double>(fr.back().t_start_ns - fr.front().t_start_ns);
    }
    out.source = VideoSource::image_sequence(std::move(files), fps);
    const cv::Mat first = read_image_bgr(r.frame_images.front());
    out.info.width = first.cols;
    out.info.height = first.rows;
    out.info.fps = fps;
    out.info.frame_count = static_cast<long>(r.frame_images.size());
    if (r.log.intrinsics &&
        (r.log.intrinsics->width != first.cols || r.log.intrinsics->height != first.rows)) {
      hints.video_width = first.cols;
      hints.video_height = first.rows;
      out.recording = core::open_recording(path, hints);
    }
  }
  return out;
}

std::string describe_short_video(const VideoRecording& r) {
  const long expected = r.info.frame_count;
  const long held = r.demuxed.packets;
  if (held < 0 || expected <= 0 || held >= expected - (r.info.frame_count_stored ? 0 : 1))
    return {};
  return r.source.video.string() + ": the video is short or damaged: the container reports " +
         std::to_string(expected) + " frames, the file holds " + std::to_string(held) +
         " (FFmpeg: " + r.demuxed.reason + ")";
}

}  // namespace dvs::video
