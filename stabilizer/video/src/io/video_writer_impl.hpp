// Private: the writer's state, shared by the encoder and muxer (video_writer.cpp) and the copy of
// the source's other streams and tags (source_copy.cpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/video/video_io.hpp"
#include "io/av_util.hpp"

namespace dvs::video {

struct VideoWriter::Impl {
  std::unique_ptr<core::OutputFile> file;
  AVFormatContext* oc = nullptr;
  AVIOContext* io = nullptr;
  int io_errno = 0;
  av::CodecContext enc;
  AVStream* vst = nullptr;
  av::Frame frame;
  av::Packet pkt;
  av::Sws sws;
  int sws_colorspace = SWS_CS_DEFAULT;
  int sws_range = 0;
  AVPixelFormat pix_fmt = AV_PIX_FMT_YUV420P;
  PixelLayout layout = PixelLayout::kBgr;
  // The frame handed to the encoder without a copy (see wrap_i420); only for encoders that copy
  // the picture into their own buffers inside the encode call, so the caller may reuse its Mat
  // as soon as write() returns.
  av::Frame wrapped;
  bool encoder_copies_input = false;
  std::int64_t last_pts = AV_NOPTS_VALUE;
  std::int64_t time_origin_ns = 0;
  // Every frame's pts (increasing), so that each packet gets its frame's duration (the next
  // frame's pts minus its own; the last frame keeps the one before's). Without it the container
  // ends the track at the last frame's start and players drop that frame.
  std::vector<std::int64_t> sent_pts;
  std::int64_t nominal_duration = 1;
  // Copied streams.
  av::InputFormat src;
  std::vector<int> out_index;            // per source stream: output stream, or -1
  std::vector<std::int64_t> src_offset;  // per source stream: subtracted from its timestamps
  std::int64_t end_ns = -1;
  bool trim_start = false;
  bool src_done = true;
  av::Packet cpkt;

  ~Impl() {
    enc.reset();
    if (oc) {
      avformat_free_context(oc);
    }
    if (io) {
      av_freep(&io->buffer);
      avio_context_free(&io);
    }
  }

  // FFmpeg's custom I/O onto `file` (errno kept in io_errno).
  static int write_cb(void* opaque,
#if LIBAVFORMAT_VERSION_MAJOR >= 61
                      const
#endif
                      std::uint8_t* buf,
                      int size);
  static std::int64_t seek_cb(void* opaque, std::int64_t offset, int whence);

  // The container on the output's temporary file, written through custom I/O.
  void open_container(const std::filesystem::path& path, const AVOutputFormat* ofmt,
                      core::Overwrite overwrite);

  // The source's other streams, set up to be copied with their times from the first frame
  // written. Returns how many; `notes` says which were left out and why.
  int add_copied_streams(const std::filesystem::path& path, const EncodeOptions& options,
                         const AVOutputFormat* ofmt, const AVStream* src_video,
                         std::vector<std::string>& notes);
};

// Throws VideoError for a failed write, naming the I/O error when there was one, else FFmpeg's.
[[noreturn]] void write_failed(const VideoWriter::Impl& m, const std::filesystem::path& path,
                               const std::string& what, int err);

// The source video's tags, disposition and rotation (display matrix) onto the output video.
void copy_video_tags(AVFormatContext* oc, AVStream* vst, const AVFormatContext* src,
                     const AVStream* src_video);

// Copies source packets up to `until_ns` on the output clock (all of them when negative).
void pump_copied(VideoWriter::Impl& m, const std::filesystem::path& path, std::int64_t until_ns);

}  // namespace dvs::video
