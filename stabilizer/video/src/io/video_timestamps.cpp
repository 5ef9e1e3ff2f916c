#include "dvs/video/video_timestamps.hpp"

#include <algorithm>

#include "av_util.hpp"

namespace dvs::video {

std::vector<std::int64_t> read_frame_times_ns(const std::filesystem::path& video, DemuxEnd* end) {
  av::InputFormat f = av::open_input(video);
  const int vi = av::video_stream_index(f.get(), video);
  for (unsigned i = 0; i < f->nb_streams; ++i) {
    f->streams[i]->discard = static_cast<int>(i) == vi ? AVDISCARD_DEFAULT : AVDISCARD_ALL;
  }
  const AVRational tb = f->streams[vi]->time_base;
  av::Packet pkt = av::make_packet();
  std::vector<std::int64_t> pts;
  long packets = 0;
  while (true) {
    const int err = av_read_frame(f.get(), pkt.get());
    if (err == AVERROR_EOF) {
      if (end) {
        end->packets = packets;
        end->reason = av::error_string(f->pb && f->pb->error < 0 ? f->pb->error : err);
      }
      break;
    }
    if (err < 0) {
      throw VideoError(video.string() + ": read error after " + std::to_string(pts.size()) +
                       " frames (" + av::error_string(err) + ")");
    }
    if (pkt->stream_index == vi)
      ++packets;
    if (pkt->stream_index == vi && !(pkt->flags & AV_PKT_FLAG_DISCARD)) {
      const std::int64_t t = pkt->pts != AV_NOPTS_VALUE ? pkt->pts : pkt->dts;
      if (t == AV_NOPTS_VALUE) {
        av_packet_unref(pkt.get());
        throw VideoError(video.string() + ": video packet " + std::to_string(pts.size()) +
                         " has no timestamp");
      }
      pts.push_back(t);
    }
    av_packet_unref(pkt.get());
  }
  std::sort(pts.begin(), pts.end());
  std::vector<std::int64_t> ns;
  ns.reserve(pts.size());
  for (const std::int64_t t : pts) {
    ns.push_back(av::to_ns(t - pts.front(), tb));
  }
  return ns;
}

}  // namespace dvs::video
