// Private helpers over FFmpeg's C libraries (libavformat / libavcodec / libswscale / libavutil):
// RAII owners, error strings and the stream facts dvs reads (rotation, bit depth).
#pragma once

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/avutil.h>
#include <libavutil/display.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "dvs/video/video_probe.hpp"

namespace dvs::video::av {

inline std::string error_string(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(err, buf, sizeof buf);
  return buf;
}

// FFmpeg's own log lines stay quiet (x264's banner, x265's statistics, decoder complaints):
// dvs reports every failure itself, naming the file.
void quiet_logs();

struct FormatInputCloser {
  void operator()(AVFormatContext* f) const { avformat_close_input(&f); }
};
using InputFormat = std::unique_ptr<AVFormatContext, FormatInputCloser>;

struct CodecContextFree {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
using CodecContext = std::unique_ptr<AVCodecContext, CodecContextFree>;

struct FrameFree {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
using Frame = std::unique_ptr<AVFrame, FrameFree>;

struct PacketFree {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
using Packet = std::unique_ptr<AVPacket, PacketFree>;

struct SwsFree {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
using Sws = std::unique_ptr<SwsContext, SwsFree>;

inline Frame make_frame() {
  Frame f(av_frame_alloc());
  if (!f)
    throw VideoError("out of memory (av_frame_alloc)");
  return f;
}
inline Packet make_packet() {
  Packet p(av_packet_alloc());
  if (!p)
    throw VideoError("out of memory (av_packet_alloc)");
  return p;
}

// Opens `path` and reads its stream info; throws VideoError naming the file and the cause.
InputFormat open_input(const std::filesystem::path& path);
// The index of the best video stream; throws VideoError when there is none.
int video_stream_index(AVFormatContext* f, const std::filesystem::path& path);

// The clockwise rotation (0, 90, 180, 270) a player applies to show the stored frames upright,
// from the stream's display matrix (the "rotate" tag of phones).
int rotation_deg(const AVStream* s);

inline int bit_depth(AVPixelFormat fmt) {
  const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(fmt);
  return d ? d->comp[0].depth : 8;
}

// Nanoseconds of `ts` in time base `tb`.
inline std::int64_t to_ns(std::int64_t ts, AVRational tb) {
  return av_rescale_q(ts, tb, AVRational{1, 1000000000});
}

}  // namespace dvs::video::av
