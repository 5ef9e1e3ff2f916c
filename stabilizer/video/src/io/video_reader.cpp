// Decoding: a video file through libavcodec, or an image sequence, as BGR or I420 frames.
#include <algorithm>
#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "dvs/video/video_io.hpp"
#include "image_codec.hpp"
#include "io/av_util.hpp"
#include "io/decoder_frame_pool.hpp"
#include "io/frame_planes.hpp"

namespace dvs::video {

namespace fs = std::filesystem;
using av::copy_plane;
using av::i420_planes;
using av::sws_colorspace;

// ---------------------------------------------------------------------------------------------
// VideoSource

VideoSource VideoSource::image_sequence(std::vector<fs::path> files, double fps) {
  if (files.empty()) {
    throw VideoError("an image sequence needs at least one image");
  }
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    throw VideoError(files.front().string() + ": image sequence rate must be positive, got " +
                     std::to_string(fps));
  }
  VideoSource s;
  s.images = std::move(files);
  s.images_fps = fps;
  return s;
}

std::string VideoSource::describe() const {
  if (!is_images()) {
    return video.string();
  }
  if (images.size() == 1) {
    return images.front().string();
  }
  return images.front().string() + " .. " + images.back().string() + " (" +
         std::to_string(images.size()) + " images)";
}

std::vector<fs::path> VideoSource::files() const {
  return is_images() ? images : std::vector<fs::path>{video};
}

namespace {

// Takes the decoder's reference to `f` (leaving `f` empty) into `out`: its planes as views, the
// frame as their owner.
void hold_planes(AVFrame* f, bool deep, I420Planes& out) {
  av::Frame held = av::make_frame();
  av_frame_move_ref(held.get(), f);
  const int type = deep ? CV_16UC1 : CV_8UC1;
  const int w = held->width;
  const int h = held->height;
  out.y = cv::Mat(h, w, type, held->data[0], static_cast<std::size_t>(held->linesize[0]));
  out.u = cv::Mat(h / 2, w / 2, type, held->data[1], static_cast<std::size_t>(held->linesize[1]));
  out.v = cv::Mat(h / 2, w / 2, type, held->data[2], static_cast<std::size_t>(held->linesize[2]));
  out.owner = std::shared_ptr<const AVFrame>(held.release(), [](const AVFrame* p) {
    auto* frame = const_cast<AVFrame*>(p);
    av_frame_free(&frame);
  });
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// VideoReader

struct VideoReader::Impl {
  ReadOptions options;
  // Video file.
  av::InputFormat fmt;
  int vi = -1;
  av::DecoderFramePool frame_pool;  // before dec: it outlives the decoder's threads
  av::CodecContext dec;
  av::Packet pkt;
  av::Frame frame;
  av::Sws sws;
  AVRational tb{1, 1};
  std::int64_t first_pts = AV_NOPTS_VALUE;
  std::int64_t last_pts = AV_NOPTS_VALUE;
  std::int64_t step_pts = 1;
  bool sent_eof = false;
  bool done = false;
  // Image sequence.
  std::vector<fs::path> images;
  double images_fps = 0.0;
  std::size_t next_image = 0;
  cv::Mat image;
  // read_planes: where read() puts the decoder's own planes when no conversion is needed (and
  // whether it did), and the Mat it converts into otherwise.
  I420Planes* planes_out = nullptr;
  bool planes_filled = false;
  cv::Mat converted;
};

VideoReader::VideoReader(const VideoSource& source, ReadOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  if (source.is_images()) {
    path_ = source.images.front();
    impl_->images = source.images;
    impl_->images_fps = source.images_fps;
    if (!(source.images_fps > 0.0)) {
      throw VideoError(source.describe() + ": image sequence rate must be positive");
    }
    const cv::Mat first = read_image_bgr(path_);
    info_.width = first.cols;
    info_.height = first.rows;
    info_.fps = source.images_fps;
    info_.frame_count = static_cast<long>(source.images.size());
    info_.codec = info_.codec_name = "images";
    info_.pix_fmt = "bgr24";
    info_.duration_s = static_cast<double>(source.images.size()) / source.images_fps;
    impl_->image = first;
    return;
  }
  path_ = source.video;
  info_ = probe_video(path_);
  Impl& m = *impl_;
  m.fmt = av::open_input(path_);
  m.vi = av::video_stream_index(m.fmt.get(), path_);
  for (unsigned i = 0; i < m.fmt->nb_streams; ++i) {
    m.fmt->streams[i]->discard = static_cast<int>(i) == m.vi ? AVDISCARD_DEFAULT : AVDISCARD_ALL;
  }
  const AVStream* st = m.fmt->streams[m.vi];
  m.tb = st->time_base;
  const AVCodec* codec = avcodec_find_decoder(st->codecpar->codec_id);
  if (!codec) {
    throw VideoError(path_.string() + ": no decoder for its " + info_.codec_name + " video");
  }
  m.dec.reset(avcodec_alloc_context3(codec));
  if (!m.dec || avcodec_parameters_to_context(m.dec.get(), st->codecpar) < 0) {
    throw VideoError(path_.string() + ": cannot set up the " + info_.codec_name + " decoder");
  }
  m.dec->thread_count = std::max(0, options.decoder_threads);
  m.dec->thread_type = FF_THREAD_FRAME | FF_THREAD_SLICE;
  m.dec->pkt_timebase = st->time_base;
  m.frame_pool.install(m.dec.get());
  const int err = avcodec_open2(m.dec.get(), codec, nullptr);
  if (err < 0) {
    throw VideoError(path_.string() + ": cannot open the " + info_.codec_name + " decoder (" +
                     av::error_string(err) + ")");
  }
  const AVRational rate = st->avg_frame_rate.num > 0 ? st->avg_frame_rate : st->r_frame_rate;
  if (rate.num > 0 && rate.den > 0) {
    m.step_pts = std::max<std::int64_t>(1, av_rescale_q(1, av_inv_q(rate), m.tb));
  }
  m.pkt = av::make_packet();
  m.frame = av::make_frame();
  if (options.layout == PixelLayout::kI420 && (info_.width % 2 || info_.height % 2)) {
    throw VideoError(path_.string() + ": " + std::to_string(info_.width) + "x" +
                     std::to_string(info_.height) +
                     " has an odd side; 4:2:0 processing needs even sizes");
  }
  sample_bits_ =
      options.layout == PixelLayout::kI420 && options.keep_depth && info_.bit_depth > 8 ? 10 : 8;
}

VideoReader::~VideoReader() = default;

bool VideoReader::read(cv::Mat& out) {
  Impl& m = *impl_;
  if (!m.images.empty()) {
    if (m.next_image >= m.images.size()) {
      return false;
    }
    const fs::path& p = m.images[m.next_image];
    cv::Mat bgr = m.next_image == 0 ? m.image : read_image_bgr(p);
    m.image.release();
    if (bgr.cols != info_.width || bgr.rows != info_.height) {
      throw VideoError(p.string() + ": is " + std::to_string(bgr.cols) + "x" +
                       std::to_string(bgr.rows) + ", the sequence's first image " +
                       std::to_string(info_.width) + "x" + std::to_string(info_.height));
    }
    if (m.options.layout == PixelLayout::kI420) {
      if (bgr.cols % 2 || bgr.rows % 2) {
        throw VideoError(p.string() + ": odd image size; 4:2:0 processing needs even sizes");
      }
      cv::cvtColor(bgr, out, cv::COLOR_BGR2YUV_I420);
    } else {
      out = bgr;
    }
    pts_ns_ = static_cast<std::int64_t>(
        std::llround(static_cast<double>(m.next_image) * 1e9 / m.images_fps));
    ++m.next_image;
    ++next_index_;
    return true;
  }
  if (m.done) {
    return false;
  }
  // Decode the next frame.
  while (true) {
    int err = avcodec_receive_frame(m.dec.get(), m.frame.get());
    if (err == 0) {
      break;
    }
    if (err == AVERROR_EOF) {
      m.done = true;
      return false;
    }
    if (err != AVERROR(EAGAIN)) {
      throw VideoError(path_.string() + ": decoding failed at frame " +
                       std::to_string(next_index_) + " (" + av::error_string(err) + ")");
    }
    if (m.sent_eof) {
      m.done = true;
      return false;
    }
    err = av_read_frame(m.fmt.get(), m.pkt.get());
    if (err == AVERROR_EOF) {
      avcodec_send_packet(m.dec.get(), nullptr);
      m.sent_eof = true;
      continue;
    }
    if (err < 0) {
      throw VideoError(path_.string() + ": read error at frame " + std::to_string(next_index_) +
                       " (" + av::error_string(err) + ")");
    }
    if (m.pkt->stream_index == m.vi) {
      err = avcodec_send_packet(m.dec.get(), m.pkt.get());
      av_packet_unref(m.pkt.get());
      if (err < 0 && err != AVERROR(EAGAIN)) {
        throw VideoError(path_.string() + ": corrupt video data near frame " +
                         std::to_string(next_index_) + " (" + av::error_string(err) + ")");
      }
    } else {
      av_packet_unref(m.pkt.get());
    }
  }
  AVFrame* f = m.frame.get();
  std::int64_t t = f->best_effort_timestamp;
  if (t == AV_NOPTS_VALUE) {
    t = m.last_pts == AV_NOPTS_VALUE ? 0 : m.last_pts + m.step_pts;
  }
  if (m.first_pts == AV_NOPTS_VALUE) {
    m.first_pts = t;
  }
  m.last_pts = t;
  pts_ns_ = av::to_ns(t - m.first_pts, m.tb);

  const int w = f->width;
  const int h = f->height;
  if (w != info_.width || h != info_.height) {
    throw VideoError(path_.string() + ": frame " + std::to_string(next_index_) + " is " +
                     std::to_string(w) + "x" + std::to_string(h) + ", the stream " +
                     std::to_string(info_.width) + "x" + std::to_string(info_.height) +
                     " (size changes mid-stream are not supported)");
  }
  const auto src_fmt = static_cast<AVPixelFormat>(f->format);
  AVPixelFormat dst_fmt = AV_PIX_FMT_BGR24;
  std::uint8_t* dst[4] = {};
  int dst_ls[4] = {};
  if (m.options.layout == PixelLayout::kBgr) {
    out.create(h, w, CV_8UC3);
    dst[0] = out.data;
    dst_ls[0] = static_cast<int>(out.step[0]);
  } else {
    const bool deep = sample_bits_ > 8;
    dst_fmt = deep ? AV_PIX_FMT_YUV420P10LE : AV_PIX_FMT_YUV420P;
    const bool same = src_fmt == dst_fmt || (!deep && src_fmt == AV_PIX_FMT_YUVJ420P);
    if (same && m.planes_out) {
      hold_planes(f, deep, *m.planes_out);
      m.planes_filled = true;
      ++next_index_;
      return true;
    }
    out.create(h * 3 / 2, w, deep ? CV_16UC1 : CV_8UC1);
    i420_planes(out, w, h, dst, dst_ls);
    if (same) {
      const int es = deep ? 2 : 1;
      copy_plane(f->data[0], f->linesize[0], dst[0], dst_ls[0], w * es, h);
      copy_plane(f->data[1], f->linesize[1], dst[1], dst_ls[1], (w / 2) * es, h / 2);
      copy_plane(f->data[2], f->linesize[2], dst[2], dst_ls[2], (w / 2) * es, h / 2);
      av_frame_unref(f);
      ++next_index_;
      return true;
    }
  }
  m.sws.reset(sws_getCachedContext(m.sws.release(), w, h, src_fmt, w, h, dst_fmt, SWS_BILINEAR,
                                   nullptr, nullptr, nullptr));
  if (!m.sws) {
    throw VideoError(
        path_.string() + ": cannot convert " +
        std::string(av_get_pix_fmt_name(src_fmt) ? av_get_pix_fmt_name(src_fmt) : "?") + " frames");
  }
  if (dst_fmt == AV_PIX_FMT_BGR24) {
    const int* coef = sws_getCoefficients(sws_colorspace(f->colorspace));
    const int src_range = f->color_range == AVCOL_RANGE_JPEG ? 1 : 0;
    sws_setColorspaceDetails(m.sws.get(), coef, src_range, coef, 1, 0, 1 << 16, 1 << 16);
  }
  sws_scale(m.sws.get(), f->data, f->linesize, 0, h, dst, dst_ls);
  av_frame_unref(f);
  ++next_index_;
  return true;
}

bool VideoReader::read_planes(I420Planes& out) {
  Impl& m = *impl_;
  if (m.options.layout != PixelLayout::kI420) {
    throw std::logic_error("VideoReader::read_planes: the reader was not opened for kI420");
  }
  // A converted frame still viewed by an earlier I420Planes keeps its buffer; convert into a new.
  if (m.converted.u && m.converted.u->refcount > 1) {
    m.converted = cv::Mat();
  }
  m.planes_out = &out;
  m.planes_filled = false;
  bool ok = false;
  try {
    ok = read(m.converted);
  } catch (...) {
    m.planes_out = nullptr;
    throw;
  }
  m.planes_out = nullptr;
  if (ok && !m.planes_filled) {
    out = i420_planes_of(m.converted, {info_.width, info_.height});
    out.owner = std::make_shared<const cv::Mat>(m.converted);
  }
  return ok;
}

}  // namespace dvs::video
