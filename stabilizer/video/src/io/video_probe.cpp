#include "dvs/video/video_probe.hpp"

#include "av_util.hpp"

namespace dvs::video {

namespace {
std::string tag_to_string(std::uint32_t code) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((code >> (8 * i)) & 0xff);
    if (c < 32 || c >= 127) {
      return {};
    }
    s += c;
  }
  return s;
}
}  // namespace

VideoInfo probe_video(const std::filesystem::path& path) {
  av::InputFormat f = av::open_input(path);
  const int vi = av::video_stream_index(f.get(), path);
  const AVStream* s = f->streams[vi];
  const AVCodecParameters* par = s->codecpar;
  VideoInfo info;
  info.width = par->width;
  info.height = par->height;
  if (info.width <= 0 || info.height <= 0) {
    throw VideoError(path.string() + ": video stream reports no frame size");
  }
  AVRational rate = s->avg_frame_rate;
  if (rate.num <= 0 || rate.den <= 0) {
    rate = s->r_frame_rate;
  }
  info.fps = rate.num > 0 && rate.den > 0 ? av_q2d(rate) : 0.0;
  if (s->duration != AV_NOPTS_VALUE && s->duration > 0) {
    info.duration_s = static_cast<double>(s->duration) * av_q2d(s->time_base);
  } else if (f->duration != AV_NOPTS_VALUE && f->duration > 0) {
    info.duration_s = static_cast<double>(f->duration) / AV_TIME_BASE;
  }
  info.frame_count_stored = s->nb_frames > 0;
  info.frame_count = s->nb_frames > 0 ? static_cast<long>(s->nb_frames)
                                      : static_cast<long>(std::lround(info.duration_s * info.fps));
  info.codec = tag_to_string(par->codec_tag);
  const AVCodecDescriptor* desc = avcodec_descriptor_get(par->codec_id);
  info.codec_name = desc ? desc->name : "unknown";
  if (info.codec.empty()) {
    info.codec = info.codec_name;
  }
  const auto fmt = static_cast<AVPixelFormat>(par->format);
  const char* fmt_name = av_get_pix_fmt_name(fmt);
  info.pix_fmt = fmt_name ? fmt_name : "unknown";
  info.bit_depth = par->bits_per_raw_sample > 8 ? par->bits_per_raw_sample : av::bit_depth(fmt);
  if (info.bit_depth <= 0) {
    info.bit_depth = 8;
  }
  info.full_range = par->color_range == AVCOL_RANGE_JPEG || fmt == AV_PIX_FMT_YUVJ420P ||
                    fmt == AV_PIX_FMT_YUVJ422P || fmt == AV_PIX_FMT_YUVJ444P;
  info.color_space = static_cast<int>(par->color_space);
  info.rotation_deg = av::rotation_deg(s);
  for (unsigned i = 0; i < f->nb_streams; ++i) {
    if (static_cast<int>(i) == vi) {
      continue;
    }
    if (f->streams[i]->codecpar->codec_type == AVMEDIA_TYPE_AUDIO) {
      ++info.audio_streams;
    } else {
      ++info.other_streams;
    }
  }
  return info;
}

}  // namespace dvs::video
