#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>

#include <string>
#include <vector>
#include "dvs/video/i420_planes.hpp"

#include "dvs/core/io/output_file.hpp"
#include "dvs/video/video_probe.hpp"

// Video decode and encode through FFmpeg's libraries (libavformat / libavcodec / libswscale):
// frames keep the stream's timestamps, the encoder is chosen by name (libx264, libx265, mpeg4),
// audio and other streams can be copied packet for packet from the input.
namespace dvs::video {

// Where frames come from: a video file, or an ordered list of still images (JPEG, PNG: anything
// cv::imread reads) shown at a nominal rate of images_fps (frame k at k / images_fps).
struct VideoSource {
  std::filesystem::path video;
  std::vector<std::filesystem::path> images;
  double images_fps = 30.0;

  VideoSource() = default;
  // A video file (implicit, so that a path is a source).
  VideoSource(std::filesystem::path file) : video(std::move(file)) {}  // NOLINT
  VideoSource(const std::string& file) : video(file) {}                // NOLINT
  VideoSource(const char* file) : video(file) {}                       // NOLINT
  static VideoSource image_sequence(std::vector<std::filesystem::path> files, double fps);

  bool is_images() const { return !images.empty(); }
  // For messages: the video's path, or "FIRST .. LAST (N images)".
  std::string describe() const;
  // Every file read (the video, or each image), for same-file checks.
  std::vector<std::filesystem::path> files() const;
};

// The pixel layout read() returns and write() takes.
enum class PixelLayout {
  kBgr,   // CV_8UC3 BGR (8-bit whatever the stream's depth)
  kI420,  // planar 4:2:0 in one single-channel Mat of (3h/2) x w, continuous: the Y plane (h
          // rows), then U and V (w/2 x h/2 each, packed). CV_8UC1 for 8-bit samples, CV_16UC1
          // holding the samples as they are (0..1023 for 10-bit) when the reader keeps the depth.
          // Full-range (JPEG) 4:2:0 is passed through as it is, with its range tag.
};

struct ReadOptions {
  PixelLayout layout = PixelLayout::kBgr;
  // kI420 only: deliver streams deeper than 8 bits as CV_16UC1 at their own depth (else 8-bit).
  bool keep_depth = false;
  // The decoder's threads: 0 lets FFmpeg pick (frame threads, one per core and one more).
  // dvs_run's pipeline, which decodes on a thread of its own beside flow, render and encode, asks
  // for 1: on 2 cores FFmpeg's extra threads only compete with those stages and keep more frames
  // in flight (its 10 s 1080p30 bench clip: 6 % faster at ultrafast, 2 % at veryfast).
  int decoder_threads = 0;
};

// Sequential frame reader. Frames come as stored (never auto-rotated: info().rotation_deg says how
// a player turns them), in presentation order, each with its timestamp. Throws VideoError naming
// the file when it cannot be opened or decoded.
class VideoReader {
 public:
  explicit VideoReader(const VideoSource& source, ReadOptions options = {});
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  const VideoInfo& info() const { return info_; }
  // The video file, or the first image.
  const std::filesystem::path& path() const { return path_; }
  // Reads the next frame in the layout of the options; false at the end of the stream.
  bool read(cv::Mat& frame);
  // The same frame as read() in the kI420 layout (the options must ask for it), as plane views.
  // When the decoder's frames are already in that format they are the decoder's own planes, held
  // by `frame.owner`, with no copy; otherwise a converted copy. Holding many frames makes the
  // decoder allocate more buffers, it never blocks it.
  bool read_planes(I420Planes& frame);
  // Index of the next frame read() returns.
  long next_index() const { return next_index_; }
  // Presentation time of the frame read() returned last, in ns after the stream's first frame
  // (the same clock as read_frame_times_ns).
  std::int64_t pts_ns() const { return pts_ns_; }
  // Bits per sample of the frames read() returns (8, or the stream's depth with keep_depth).
  int sample_bits() const { return sample_bits_; }

  struct Impl;

 private:
  std::filesystem::path path_;
  std::unique_ptr<Impl> impl_;
  VideoInfo info_;
  long next_index_ = 0;
  std::int64_t pts_ns_ = 0;
  int sample_bits_ = 8;
};

// Converts the kI420 frames of one stream to the 8-bit BGR that VideoReader with kBgr returns for
// the same stream, bit for bit (the same libswscale conversion from the same samples), for code
// that must see exactly what a BGR reader sees (dvs_train's flow loader reads BGR).
class BgrConverter {
 public:
  explicit BgrConverter(const VideoInfo& info);
  ~BgrConverter();
  BgrConverter(const BgrConverter&) = delete;
  BgrConverter& operator=(const BgrConverter&) = delete;
  void convert(const cv::Mat& i420, cv::Mat& bgr);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

enum class Codec {
  kMp4v,  // MPEG-4 part 2 (FFmpeg's mpeg4 encoder)
  kH264,  // libx264
  kHevc,  // libx265
};

// Parses "h264" / "avc1" / "x264" / "libx264", "hevc" / "h265" / "x265" / "libx265", "mp4v" /
// "mpeg4" (case-insensitive); throws std::invalid_argument listing them.
Codec parse_codec(const std::string& name);
std::string codec_name(Codec codec);

struct EncodeOptions {
  Codec codec = Codec::kH264;
  // Constant rate factor (x264 / x265, 0..51); -1 = dvs's default for the codec (x264 20, x265
  // 24; mpeg4 uses a fixed quantiser of 3). Ignored when bitrate > 0.
  int crf = -1;
  // x264 / x265 preset (ultrafast .. placebo); empty = "veryfast".
  std::string preset;
  std::int64_t bitrate = 0;  // > 0: average bit rate in bit/s instead of CRF
  // Encoder pixel format: "yuv420p" or "yuv420p10le" (10-bit, x264 / x265); empty = yuv420p.
  std::string pix_fmt;
  PixelLayout layout = PixelLayout::kBgr;  // what write() takes
  core::Overwrite overwrite = core::Overwrite::kYes;
  // Copy from this file every stream but its video (audio, subtitles, data: packet for packet),
  // its container and stream metadata, the video stream's rotation tag and colour tags. Copied
  // packets are shifted by -time_origin_ns (the source video's clock, as VideoReader::pts_ns) and
  // those wholly before it are dropped; with a positive time_end_ns those at or after it too.
  std::filesystem::path copy_from;
  std::int64_t time_origin_ns = 0;
  std::int64_t time_end_ns = -1;
};

// Checks everything VideoWriter would check about `path` and `options` without creating anything
// (folder, overwrite policy, container for the extension, encoder present, pixel format, preset,
// CRF), so that a tool can refuse a bad output before doing any work. Throws VideoError
// or core::OutputError (core::OutputRefused for an existing file) naming the cause.
void check_video_output(const std::filesystem::path& path, const EncodeOptions& options);

// The warning for a video written to `path` from an input rotated by `rotation_deg` (clockwise)
// when its container cannot store the rotation (FFmpeg's Matroska muxer), else empty.
std::string rotation_dropped_by(const std::filesystem::path& path, int rotation_deg);

// Writes a video through an OutputFile (unique temporary name beside the target, every write
// checked, renamed only after the trailer is written): an interrupted or failed run never leaves
// a truncated file under the final name and never touches an existing one. The container comes
// from the extension (.mp4, .mov, .mkv, ...). The destructor without close() removes the
// temporary file.
class VideoWriter {
 public:
  VideoWriter(const std::filesystem::path& path, cv::Size size, double fps,
              Codec codec = Codec::kMp4v);
  VideoWriter(const std::filesystem::path& path, cv::Size size, double fps,
              const EncodeOptions& options);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Appends a frame of exactly the size given at construction, in the options' layout (else
  // VideoError), at frame index / fps.
  void write(const cv::Mat& frame);
  // Appends a frame shown at t_ns (strictly increasing; the source's clock, see time_origin_ns).
  void write(const cv::Mat& frame, std::int64_t t_ns);
  // Flushes the encoder, writes the trailer and the copied streams' rest, then renames the
  // temporary file to the target. Throws VideoError when anything failed (disk full included);
  // the target is then untouched.
  void close();

  const std::filesystem::path& temporary_path() const;
  long frames_written() const { return frames_written_; }
  // The encoder's name, e.g. "libx264".
  const std::string& fourcc() const { return encoder_name_; }
  // The encoder's pixel format, e.g. "yuv420p10le".
  const std::string& pix_fmt() const { return pix_fmt_; }
  // Streams of copy_from that were copied / left out (the container cannot hold them).
  int copied_streams() const { return copied_streams_; }
  const std::vector<std::string>& notes() const { return notes_; }

  struct Impl;

 private:
  std::filesystem::path path_;
  std::unique_ptr<Impl> impl_;
  cv::Size size_;
  double fps_ = 0.0;
  long frames_written_ = 0;
  std::string encoder_name_;
  std::string pix_fmt_;
  int copied_streams_ = 0;
  std::vector<std::string> notes_;
  bool closed_ = false;
};

}  // namespace dvs::video
