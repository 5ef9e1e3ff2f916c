// The gpmd track through libavformat, and the udta GPMF box (which libavformat does not expose)
// by walking the MP4 boxes.
#include "dvs/video/gpmf_demux.hpp"

#include <algorithm>
#include <fstream>
#include <limits>

#include "io/av_util.hpp"

namespace dvs::video {
namespace {

constexpr std::uint64_t kMaxUdtaGpmfBytes = 1u << 20;

std::uint64_t be(const unsigned char* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) {
    v = (v << 8) | p[i];
  }
  return v;
}

// The payload [offset, size] of the first child box `type` in [begin, end) of the file; nullopt
// when absent or when a box header is malformed (the container is libavformat's to judge).
std::optional<std::pair<std::uint64_t, std::uint64_t>> find_box(std::ifstream& f,
                                                                std::uint64_t begin,
                                                                std::uint64_t end,
                                                                const char* type) {
  std::uint64_t at = begin;
  while (at + 8 <= end) {
    unsigned char h[16];
    f.seekg(static_cast<std::streamoff>(at));
    if (!f.read(reinterpret_cast<char*>(h), 8)) {
      return std::nullopt;
    }
    std::uint64_t size = be(h, 4);
    std::uint64_t header = 8;
    if (size == 1) {
      if (at + 16 > end || !f.read(reinterpret_cast<char*>(h + 8), 8)) {
        return std::nullopt;
      }
      size = be(h + 8, 8);
      header = 16;
    } else if (size == 0) {
      size = end - at;
    }
    if (size < header || size > end - at) {
      return std::nullopt;
    }
    if (std::equal(h + 4, h + 8, type)) {
      return std::make_pair(at + header, size - header);
    }
    at += size;
  }
  return std::nullopt;
}

std::vector<std::uint8_t> read_udta_gpmf(const std::filesystem::path& video) {
  std::ifstream f(video, std::ios::binary);
  std::error_code ec;
  const std::uint64_t file_size = std::filesystem::file_size(video, ec);
  if (!f || ec) {
    return {};
  }
  const auto moov = find_box(f, 0, file_size, "moov");
  if (!moov) {
    return {};
  }
  const auto udta = find_box(f, moov->first, moov->first + moov->second, "udta");
  if (!udta) {
    return {};
  }
  const auto gpmf = find_box(f, udta->first, udta->first + udta->second, "GPMF");
  if (!gpmf || gpmf->second > kMaxUdtaGpmfBytes) {
    return {};
  }
  std::vector<std::uint8_t> bytes(gpmf->second);
  f.clear();
  f.seekg(static_cast<std::streamoff>(gpmf->first));
  if (!f.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()))) {
    return {};
  }
  return bytes;
}

}  // namespace

std::optional<GpmfTrack> demux_gpmf(const std::filesystem::path& video) {
  av::InputFormat f;
  try {
    f = av::open_input(video);
  } catch (const VideoError&) {
    return std::nullopt;
  }
  int gi = -1;
  for (unsigned i = 0; i < f->nb_streams; ++i) {
    if (f->streams[i]->codecpar->codec_tag == MKTAG('g', 'p', 'm', 'd')) {
      gi = static_cast<int>(i);
      break;
    }
  }
  if (gi < 0) {
    return std::nullopt;
  }
  const int vi = av::video_stream_index(f.get(), video);
  for (unsigned i = 0; i < f->nb_streams; ++i) {
    const bool keep = static_cast<int>(i) == gi || static_cast<int>(i) == vi;
    f->streams[i]->discard = keep ? AVDISCARD_DEFAULT : AVDISCARD_ALL;
  }
  const AVRational gtb = f->streams[gi]->time_base;
  const AVRational vtb = f->streams[vi]->time_base;
  GpmfTrack track;
  if (const AVDictionaryEntry* e = av_dict_get(f->metadata, "firmware", nullptr, 0)) {
    track.firmware = e->value;
  }
  std::int64_t first_video_ns = std::numeric_limits<std::int64_t>::max();
  av::Packet pkt = av::make_packet();
  while (true) {
    const int err = av_read_frame(f.get(), pkt.get());
    if (err == AVERROR_EOF) {
      break;
    }
    if (err < 0) {
      throw VideoError(video.string() + ": read error in the gpmd track (" + av::error_string(err) +
                       ")");
    }
    const std::int64_t t = pkt->pts != AV_NOPTS_VALUE ? pkt->pts : pkt->dts;
    if (pkt->stream_index == vi && !(pkt->flags & AV_PKT_FLAG_DISCARD) && t != AV_NOPTS_VALUE) {
      first_video_ns = std::min(first_video_ns, av::to_ns(t, vtb));
    } else if (pkt->stream_index == gi) {
      if (t == AV_NOPTS_VALUE || pkt->duration <= 0) {
        const std::size_t k = track.packets.size();
        av_packet_unref(pkt.get());
        throw VideoError(video.string() + ": gpmd packet " + std::to_string(k) +
                         " has no timestamp or duration");
      }
      core::GpmfPacket p;
      p.bytes.assign(pkt->data, pkt->data + pkt->size);
      p.start_ns = av::to_ns(t, gtb);
      p.duration_ns = av::to_ns(t + pkt->duration, gtb) - p.start_ns;
      track.packets.push_back(std::move(p));
    }
    av_packet_unref(pkt.get());
  }
  if (first_video_ns == std::numeric_limits<std::int64_t>::max()) {
    throw VideoError(video.string() + ": no video packet has a timestamp");
  }
  for (auto& p : track.packets) {
    p.start_ns -= first_video_ns;
  }
  std::sort(
      track.packets.begin(), track.packets.end(),
      [](const core::GpmfPacket& a, const core::GpmfPacket& b) { return a.start_ns < b.start_ns; });
  track.udta_gpmf = read_udta_gpmf(video);
  return track;
}

std::optional<core::GpmfTelemetry> read_gpmf_file(const std::filesystem::path& video) {
  std::optional<GpmfTrack> track = demux_gpmf(video);
  if (!track) {
    return std::nullopt;
  }
  core::GpmfTelemetry t =
      core::read_gpmf_telemetry(track->packets, track->udta_gpmf, video.string());
  if (!track->firmware.empty()) {
    t.settings.emplace("firmware", track->firmware);
  }
  return t;
}

}  // namespace dvs::video
