// What the output takes from the source (EncodeOptions::copy_from): the video's tags and
// rotation, and its other streams (audio, metadata tracks) copied packet by packet, trimmed to
// the frames written.
#include <cstring>

#include "io/video_writer_impl.hpp"

namespace dvs::video {

namespace fs = std::filesystem;

void copy_video_tags(AVFormatContext* oc, AVStream* vst, const AVFormatContext* src,
                     const AVStream* src_video) {
  av_dict_copy(&oc->metadata, src->metadata, 0);
  av_dict_copy(&vst->metadata, src_video->metadata, 0);
  av_dict_set(&vst->metadata, "encoder", nullptr, 0);
  vst->disposition = src_video->disposition;
  size_t sd_size = 0;
  const std::uint8_t* sd = av_stream_get_side_data(src_video, AV_PKT_DATA_DISPLAYMATRIX, &sd_size);
  if (sd && sd_size >= 9 * sizeof(std::int32_t)) {
    std::uint8_t* dst = av_stream_new_side_data(vst, AV_PKT_DATA_DISPLAYMATRIX, sd_size);
    if (dst) {
      std::memcpy(dst, sd, sd_size);
    }
  }
}

// The source's other streams, set up to be copied with their times from the first frame
// written. Returns how many; `notes` says which were left out and why.
int VideoWriter::Impl::add_copied_streams(const fs::path& path, const EncodeOptions& options,
                                          const AVOutputFormat* ofmt, const AVStream* src_video,
                                          std::vector<std::string>& notes) {
  int copied = 0;
  const std::int64_t video_start =
      src_video->start_time != AV_NOPTS_VALUE ? src_video->start_time : 0;
  const std::int64_t origin_ns =
      av::to_ns(video_start, src_video->time_base) + options.time_origin_ns;
  out_index.assign(src->nb_streams, -1);
  src_offset.assign(src->nb_streams, 0);
  for (unsigned i = 0; i < src->nb_streams; ++i) {
    AVStream* s = src->streams[i];
    if (s == src_video) {
      s->discard = AVDISCARD_ALL;
      continue;
    }
    const AVCodecDescriptor* d = avcodec_descriptor_get(s->codecpar->codec_id);
    const std::string what = "stream #" + std::to_string(i) + " (" +
                             av_get_media_type_string(s->codecpar->codec_type) + ", " +
                             (d ? d->name : "unknown codec") + ")";
    if (s->codecpar->codec_id == AV_CODEC_ID_NONE ||
        avformat_query_codec(ofmt, s->codecpar->codec_id, FF_COMPLIANCE_NORMAL) != 1 ||
        s->codecpar->codec_type == AVMEDIA_TYPE_ATTACHMENT) {
      notes.push_back(what + " of " + options.copy_from.string() + " left out: the " + ofmt->name +
                      " container cannot hold it");
      s->discard = AVDISCARD_ALL;
      continue;
    }
    AVStream* o = avformat_new_stream(oc, nullptr);
    if (!o || avcodec_parameters_copy(o->codecpar, s->codecpar) < 0) {
      throw VideoError(path.string() + ": cannot add copied " + what);
    }
    o->codecpar->codec_tag = 0;
    o->time_base = s->time_base;
    o->disposition = s->disposition;
    av_dict_copy(&o->metadata, s->metadata, 0);
    out_index[i] = o->index;
    src_offset[i] = av_rescale_q(origin_ns, AVRational{1, 1000000000}, s->time_base);
    ++copied;
  }
  trim_start = options.time_origin_ns > 0;
  end_ns = options.time_end_ns;
  src_done = copied == 0;
  cpkt = av::make_packet();
  return copied;
}

void pump_copied(VideoWriter::Impl& m, const fs::path& path, std::int64_t until_ns) {
  while (!m.src_done) {
    AVPacket* p = m.cpkt.get();
    const int err = av_read_frame(m.src.get(), p);
    if (err == AVERROR_EOF) {
      m.src_done = true;
      return;
    }
    if (err < 0) {
      throw VideoError(path.string() + ": reading the streams to copy failed (" +
                       av::error_string(err) + ")");
    }
    const int si = p->stream_index;
    const int oi = si >= 0 && si < static_cast<int>(m.out_index.size()) ? m.out_index[si] : -1;
    if (oi < 0) {
      av_packet_unref(p);
      continue;
    }
    const AVRational stb = m.src->streams[si]->time_base;
    const std::int64_t off = m.src_offset[si];
    if (p->pts != AV_NOPTS_VALUE)
      p->pts -= off;
    if (p->dts != AV_NOPTS_VALUE)
      p->dts -= off;
    const std::int64_t t = p->pts != AV_NOPTS_VALUE ? p->pts : p->dts;
    const std::int64_t t_ns = t == AV_NOPTS_VALUE ? 0 : av::to_ns(t, stb);
    if ((m.trim_start && t != AV_NOPTS_VALUE && t + p->duration <= 0) ||
        (m.end_ns > 0 && t_ns >= m.end_ns)) {
      av_packet_unref(p);
      continue;
    }
    p->stream_index = oi;
    av_packet_rescale_ts(p, stb, m.oc->streams[oi]->time_base);
    p->pos = -1;
    const int w = av_interleaved_write_frame(m.oc, p);
    if (w < 0 || m.io_errno) {
      write_failed(m, path, "writing a copied packet failed", w);
    }
    if (until_ns >= 0 && t_ns > until_ns) {
      return;
    }
  }
}

}  // namespace dvs::video
