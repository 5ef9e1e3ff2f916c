// Tiny clips for the video I/O tests, written here with FFmpeg's libraries (never the ffmpeg
// command): MPEG-4 video at chosen timestamps, optionally an AAC tone and a rotation tag.
#pragma once

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/channel_layout.h>
#include <libavutil/display.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace dvs::video::testing {

struct TestClip {
  std::vector<cv::Mat> frames;     // BGR, all one even size
  std::vector<std::int64_t> t_ms;  // presentation time of each frame (time base 1/1000)
  double audio_s = 0.0;            // > 0: a 440 Hz mono AAC track this long
  int rotation_deg = 0;            // clockwise display rotation tag (0, 90, 180, 270)
};

inline void check(int err, const char* what) {
  if (err < 0) {
    char buf[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(err, buf, sizeof buf);
    throw std::runtime_error(std::string("test clip: ") + what + ": " + buf);
  }
}

inline void write_test_clip(const std::filesystem::path& path, const TestClip& clip) {
  AVFormatContext* oc = nullptr;
  check(avformat_alloc_output_context2(&oc, nullptr, nullptr, path.c_str()), "container");
  const int w = clip.frames.front().cols;
  const int h = clip.frames.front().rows;
  // Video: mpeg4, time base 1 ms.
  const AVCodec* vcodec = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
  AVCodecContext* vc = avcodec_alloc_context3(vcodec);
  vc->width = w;
  vc->height = h;
  vc->pix_fmt = AV_PIX_FMT_YUV420P;
  vc->time_base = AVRational{1, 1000};
  vc->framerate = AVRational{30, 1};
  vc->flags |= AV_CODEC_FLAG_QSCALE;
  vc->global_quality = FF_QP2LAMBDA * 2;
  vc->max_b_frames = 0;
  if (oc->oformat->flags & AVFMT_GLOBALHEADER)
    vc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  check(avcodec_open2(vc, vcodec, nullptr), "video encoder");
  AVStream* vs = avformat_new_stream(oc, nullptr);
  check(avcodec_parameters_from_context(vs->codecpar, vc), "video stream");
  vs->time_base = vc->time_base;
  if (clip.rotation_deg != 0) {
    auto* m = reinterpret_cast<std::int32_t*>(
        av_stream_new_side_data(vs, AV_PKT_DATA_DISPLAYMATRIX, 9 * sizeof(std::int32_t)));
    av_display_rotation_set(m, static_cast<double>(clip.rotation_deg));  // clockwise
  }
  // Audio: AAC, 48 kHz mono.
  AVCodecContext* ac = nullptr;
  AVStream* as = nullptr;
  if (clip.audio_s > 0) {
    const AVCodec* acodec = avcodec_find_encoder(AV_CODEC_ID_AAC);
    ac = avcodec_alloc_context3(acodec);
    ac->sample_fmt = AV_SAMPLE_FMT_FLTP;
    ac->sample_rate = 48000;
    av_channel_layout_default(&ac->ch_layout, 1);
    ac->bit_rate = 64000;
    ac->time_base = AVRational{1, 48000};
    if (oc->oformat->flags & AVFMT_GLOBALHEADER)
      ac->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    check(avcodec_open2(ac, acodec, nullptr), "audio encoder");
    as = avformat_new_stream(oc, nullptr);
    check(avcodec_parameters_from_context(as->codecpar, ac), "audio stream");
    as->time_base = ac->time_base;
  }
  check(avio_open(&oc->pb, path.c_str(), AVIO_FLAG_WRITE), "open");
  check(avformat_write_header(oc, nullptr), "header");
  AVPacket* pkt = av_packet_alloc();
  auto drain = [&](AVCodecContext* c, AVStream* s) {
    while (avcodec_receive_packet(c, pkt) == 0) {
      if (c == vc) {  // each frame lasts until the next (the last one as long as the one before)
        const auto it = std::find(clip.t_ms.begin(), clip.t_ms.end(), pkt->pts);
        const auto k = static_cast<std::size_t>(it - clip.t_ms.begin());
        pkt->duration = k + 1 < clip.t_ms.size() ? clip.t_ms[k + 1] - clip.t_ms[k]
                        : k > 0                  ? clip.t_ms[k] - clip.t_ms[k - 1]
                                                 : 33;
      }
      av_packet_rescale_ts(pkt, c->time_base, s->time_base);
      pkt->stream_index = s->index;
      check(av_interleaved_write_frame(oc, pkt), "write");
    }
  };
  AVFrame* f = av_frame_alloc();
  f->format = AV_PIX_FMT_YUV420P;
  f->width = w;
  f->height = h;
  check(av_frame_get_buffer(f, 0), "frame");
  SwsContext* sws = sws_getContext(w, h, AV_PIX_FMT_BGR24, w, h, AV_PIX_FMT_YUV420P, SWS_BILINEAR,
                                   nullptr, nullptr, nullptr);
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    check(av_frame_make_writable(f), "writable");
    const std::uint8_t* src[1] = {clip.frames[i].data};
    const int ls[1] = {static_cast<int>(clip.frames[i].step[0])};
    sws_scale(sws, src, ls, 0, h, f->data, f->linesize);
    f->pts = clip.t_ms[i];
    check(avcodec_send_frame(vc, f), "send video");
    drain(vc, vs);
  }
  check(avcodec_send_frame(vc, nullptr), "flush video");
  drain(vc, vs);
  if (ac) {
    AVFrame* a = av_frame_alloc();
    a->format = ac->sample_fmt;
    a->nb_samples = ac->frame_size;
    check(av_channel_layout_copy(&a->ch_layout, &ac->ch_layout), "layout");
    check(av_frame_get_buffer(a, 0), "audio frame");
    const auto total = static_cast<std::int64_t>(clip.audio_s * 48000);
    for (std::int64_t s0 = 0; s0 < total; s0 += ac->frame_size) {
      check(av_frame_make_writable(a), "writable");
      auto* d = reinterpret_cast<float*>(a->data[0]);
      for (int k = 0; k < ac->frame_size; ++k)
        d[k] = 0.3f * static_cast<float>(std::sin(2 * M_PI * 440.0 * (s0 + k) / 48000.0));
      a->pts = s0;
      check(avcodec_send_frame(ac, a), "send audio");
      drain(ac, as);
    }
    check(avcodec_send_frame(ac, nullptr), "flush audio");
    drain(ac, as);
    av_frame_free(&a);
  }
  check(av_write_trailer(oc), "trailer");
  sws_freeContext(sws);
  av_frame_free(&f);
  av_packet_free(&pkt);
  avcodec_free_context(&vc);
  if (ac)
    avcodec_free_context(&ac);
  avio_closep(&oc->pb);
  avformat_free_context(oc);
}

// Per stream of `path`: packet count and the span of its timestamps in seconds (first pts to
// last pts + duration), read by demuxing only.
struct StreamSpan {
  AVMediaType type = AVMEDIA_TYPE_UNKNOWN;
  long packets = 0;
  double start_s = 0.0;
  double end_s = 0.0;
};
inline std::vector<StreamSpan> stream_spans(const std::filesystem::path& path) {
  AVFormatContext* f = nullptr;
  check(avformat_open_input(&f, path.c_str(), nullptr, nullptr), "open for spans");
  check(avformat_find_stream_info(f, nullptr), "stream info");
  std::vector<StreamSpan> spans(f->nb_streams);
  std::vector<std::int64_t> lo(f->nb_streams, INT64_MAX), hi(f->nb_streams, INT64_MIN);
  AVPacket* p = av_packet_alloc();
  while (av_read_frame(f, p) >= 0) {
    const int s = p->stream_index;
    spans[s].packets++;
    if (p->pts != AV_NOPTS_VALUE) {
      lo[s] = std::min(lo[s], p->pts);
      hi[s] = std::max(hi[s], p->pts + p->duration);
    }
    av_packet_unref(p);
  }
  for (unsigned i = 0; i < f->nb_streams; ++i) {
    spans[i].type = f->streams[i]->codecpar->codec_type;
    const double tb = av_q2d(f->streams[i]->time_base);
    spans[i].start_s = static_cast<double>(lo[i]) * tb;
    spans[i].end_s = static_cast<double>(hi[i]) * tb;
  }
  av_packet_free(&p);
  avformat_close_input(&f);
  return spans;
}

}  // namespace dvs::video::testing
