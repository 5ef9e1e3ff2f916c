// Encoding and muxing: frames through libavcodec into a container written through custom I/O
// onto a core::OutputFile, committed on close.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <string_view>
#include <system_error>

#include "io/encoder_choice.hpp"
#include "io/frame_planes.hpp"
#include "io/video_writer_impl.hpp"

namespace dvs::video {

namespace fs = std::filesystem;
using av::copy_plane;
using av::i420_planes;
using av::sws_colorspace;
using av::wrap_i420;

int VideoWriter::Impl::write_cb(void* opaque,
#if LIBAVFORMAT_VERSION_MAJOR >= 61
                                const
#endif
                                std::uint8_t* buf,
                                int size) {
  auto* self = static_cast<Impl*>(opaque);
  const std::uint8_t* p = buf;
  std::size_t left = static_cast<std::size_t>(size);
  while (left > 0) {
    const ssize_t n = ::write(self->file->fd(), p, left);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      if (self->io_errno == 0) {
        self->io_errno = errno;
      }
      return AVERROR(errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return size;
}

std::int64_t VideoWriter::Impl::seek_cb(void* opaque, std::int64_t offset, int whence) {
  auto* self = static_cast<Impl*>(opaque);
  const int fd = self->file->fd();
  if (whence == AVSEEK_SIZE) {
    struct stat st {};
    return ::fstat(fd, &st) == 0 ? static_cast<std::int64_t>(st.st_size) : AVERROR(errno);
  }
  const off_t r = ::lseek(fd, static_cast<off_t>(offset), whence & ~AVSEEK_FORCE);
  if (r < 0) {
    if (self->io_errno == 0) {
      self->io_errno = errno;
    }
    return AVERROR(errno);
  }
  return r;
}

// The container on the output's temporary file, written through custom I/O.
void VideoWriter::Impl::open_container(const fs::path& path, const AVOutputFormat* ofmt,
                                       core::Overwrite overwrite) {
  file = std::make_unique<core::OutputFile>(path, overwrite);
  if (avformat_alloc_output_context2(&oc, ofmt, nullptr, path.c_str()) < 0 || !oc) {
    throw VideoError(path.string() + ": cannot set up the " + ofmt->name + " container");
  }
  constexpr int kIoBuffer = 1 << 16;
  auto* buf = static_cast<unsigned char*>(av_malloc(kIoBuffer));
  io = avio_alloc_context(buf, kIoBuffer, 1, this, nullptr, &Impl::write_cb, &Impl::seek_cb);
  if (!io) {
    av_free(buf);
    throw VideoError("out of memory (avio_alloc_context)");
  }
  oc->pb = io;
  oc->flags |= AVFMT_FLAG_CUSTOM_IO;
}

VideoWriter::VideoWriter(const fs::path& path, cv::Size size, double fps, Codec codec)
    : VideoWriter(path, size, fps, [codec] {
        EncodeOptions o;
        o.codec = codec;
        return o;
      }()) {}

VideoWriter::VideoWriter(const fs::path& path, cv::Size size, double fps,
                         const EncodeOptions& options)
    : path_(path), impl_(std::make_unique<Impl>()), size_(size), fps_(fps) {
  av::quiet_logs();
  Impl& m = *impl_;
  m.layout = options.layout;
  m.time_origin_ns = options.time_origin_ns;
  if (size.width <= 0 || size.height <= 0) {
    throw VideoError(path.string() + ": cannot write a video of size " +
                     std::to_string(size.width) + "x" + std::to_string(size.height));
  }
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    throw VideoError(path.string() + ": frame rate must be positive, got " + std::to_string(fps));
  }
  const EncoderChoice choice = choose_encoder(path, options);
  const AVOutputFormat* ofmt = choice.ofmt;
  const AVCodec* codec = choice.codec;
  const char* enc_name = codec->name;
  encoder_name_ = enc_name;
  m.pix_fmt = choice.pix_fmt;
  pix_fmt_ = av_get_pix_fmt_name(choice.pix_fmt);
  if (m.layout == PixelLayout::kI420 && (size.width % 2 || size.height % 2)) {
    throw VideoError(path.string() + ": 4:2:0 frames need even sizes, got " +
                     std::to_string(size.width) + "x" + std::to_string(size.height));
  }
  if (codec->id != AV_CODEC_ID_MPEG4 && (size.width % 2 || size.height % 2)) {
    throw VideoError(path.string() + ": " + enc_name + " needs even frame sizes, got " +
                     std::to_string(size.width) + "x" + std::to_string(size.height));
  }

  // The source of copied streams and tags.
  const AVStream* src_video = nullptr;
  if (!options.copy_from.empty()) {
    m.src = av::open_input(options.copy_from);
    const int svi = av::video_stream_index(m.src.get(), options.copy_from);
    src_video = m.src->streams[svi];
  }

  // The encoder's time base: the source video's (timestamps are kept exactly), else 1/fps.
  AVRational rate = av_d2q(fps, 1000000);
  AVRational tb = av_inv_q(rate);
  if (src_video && src_video->time_base.num > 0) {
    tb = src_video->time_base;
    if (src_video->avg_frame_rate.num > 0 && src_video->avg_frame_rate.den > 0) {
      rate = src_video->avg_frame_rate;
    }
  }

  // Output file and container.
  m.open_container(path, ofmt, options.overwrite);
  m.enc.reset(avcodec_alloc_context3(codec));
  AVCodecContext* c = m.enc.get();
  c->width = size.width;
  c->height = size.height;
  c->pix_fmt = m.pix_fmt;
  c->time_base = tb;
  c->framerate = rate;
  c->sample_aspect_ratio = AVRational{1, 1};
  c->thread_count = 0;
  if (src_video) {
    const AVCodecParameters* sp = src_video->codecpar;
    c->color_range = sp->color_range;
    c->colorspace = sp->color_space;
    c->color_primaries = sp->color_primaries;
    c->color_trc = sp->color_trc;
    c->chroma_sample_location = sp->chroma_location;
    if (sp->sample_aspect_ratio.num > 0) {
      c->sample_aspect_ratio = sp->sample_aspect_ratio;
    }
  }
  m.sws_colorspace = sws_colorspace(c->colorspace);
  m.sws_range = c->color_range == AVCOL_RANGE_JPEG ? 1 : 0;
  if (m.oc->oformat->flags & AVFMT_GLOBALHEADER) {
    c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  }
  set_encoder_quality(c, path, options, enc_name);
  m.nominal_duration = std::max<std::int64_t>(1, av_rescale_q(1, av_inv_q(rate), tb));
  int err = avcodec_open2(c, codec, nullptr);
  if (err < 0) {
    throw VideoError(path.string() + ": cannot open encoder " + enc_name + " (" +
                     av::error_string(err) + ")");
  }
  m.vst = avformat_new_stream(m.oc, nullptr);
  if (!m.vst || avcodec_parameters_from_context(m.vst->codecpar, c) < 0) {
    throw VideoError(path.string() + ": cannot add the video stream");
  }
  m.vst->time_base = c->time_base;
  m.vst->avg_frame_rate = rate;
  if (options.codec == Codec::kHevc && std::string(ofmt->name).find("mp4") != std::string::npos) {
    m.vst->codecpar->codec_tag = MKTAG('h', 'v', 'c', '1');  // what Apple players expect
  }

  if (src_video) {
    copy_video_tags(m.oc, m.vst, m.src.get(), src_video);
    copied_streams_ = m.add_copied_streams(path, options, ofmt, src_video, notes_);
  }
  av_dict_set(&m.oc->metadata, "encoder", nullptr, 0);

  err = avformat_write_header(m.oc, nullptr);
  if (err < 0 || m.io_errno) {
    throw VideoError(path.string() + ": cannot write the " + ofmt->name + " header (" +
                     (m.io_errno ? std::error_code(m.io_errno, std::generic_category()).message()
                                 : av::error_string(err)) +
                     ")");
  }
  m.frame = av::make_frame();
  m.frame->format = m.pix_fmt;
  m.frame->width = size.width;
  m.frame->height = size.height;
  if (av_frame_get_buffer(m.frame.get(), 0) < 0) {
    throw VideoError("out of memory (av_frame_get_buffer)");
  }
  m.wrapped = av::make_frame();
  // libx264 and libx265 copy the picture into their own frames inside the encode call (FFmpeg's
  // native encoders may keep a reference to it for B-frame reordering instead).
  m.encoder_copies_input =
      std::string_view(enc_name) == "libx264" || std::string_view(enc_name) == "libx265";
  m.pkt = av::make_packet();
}

VideoWriter::~VideoWriter() = default;

const fs::path& VideoWriter::temporary_path() const {
  return impl_->file->temporary_path();
}

[[noreturn]] void write_failed(const VideoWriter::Impl& m, const fs::path& path,
                               const std::string& what, int err) {
  throw VideoError(path.string() + ": " + what + " (" +
                   (m.io_errno ? std::error_code(m.io_errno, std::generic_category()).message()
                               : av::error_string(err)) +
                   ")");
}

namespace {

void drain_encoder(VideoWriter::Impl& m, const fs::path& path) {
  while (true) {
    const int err = avcodec_receive_packet(m.enc.get(), m.pkt.get());
    if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) {
      return;
    }
    if (err < 0) {
      throw VideoError(path.string() + ": encoding failed (" + av::error_string(err) + ")");
    }
    m.pkt->stream_index = m.vst->index;
    if (m.pkt->duration <= 0 && m.pkt->pts != AV_NOPTS_VALUE) {
      const auto it = std::upper_bound(m.sent_pts.begin(), m.sent_pts.end(), m.pkt->pts);
      if (it != m.sent_pts.end()) {
        m.pkt->duration = *it - m.pkt->pts;
      } else if (m.sent_pts.size() >= 2) {
        m.pkt->duration = m.sent_pts.back() - m.sent_pts[m.sent_pts.size() - 2];
      } else {
        m.pkt->duration = m.nominal_duration;
      }
    }
    av_packet_rescale_ts(m.pkt.get(), m.enc->time_base, m.vst->time_base);
    const int w = av_interleaved_write_frame(m.oc, m.pkt.get());
    if (w < 0 || m.io_errno) {
      write_failed(m, path, "writing the video failed", w);
    }
  }
}

}  // namespace

void VideoWriter::write(const cv::Mat& frame) {
  write(frame,
        static_cast<std::int64_t>(std::llround(static_cast<double>(frames_written_) * 1e9 / fps_)) +
            impl_->time_origin_ns);
}

void VideoWriter::write(const cv::Mat& in, std::int64_t t_ns) {
  Impl& m = *impl_;
  if (closed_) {
    throw VideoError(path_.string() + ": write after close");
  }
  const int w = size_.width;
  const int h = size_.height;
  const bool deep = m.pix_fmt == AV_PIX_FMT_YUV420P10LE;
  if (m.layout == PixelLayout::kBgr) {
    if (in.cols != w || in.rows != h || in.type() != CV_8UC3) {
      throw VideoError(path_.string() + ": frame " + std::to_string(frames_written_) + " is " +
                       std::to_string(in.cols) + "x" + std::to_string(in.rows) + " type " +
                       std::to_string(in.type()) + ", expected " + std::to_string(w) + "x" +
                       std::to_string(h) + " 8-bit BGR");
    }
  } else if (in.cols != w || in.rows != h * 3 / 2 || in.type() != (deep ? CV_16UC1 : CV_8UC1) ||
             !in.isContinuous()) {
    throw VideoError(path_.string() + ": frame " + std::to_string(frames_written_) +
                     " is not a continuous " + (deep ? "16-bit " : "8-bit ") + std::to_string(w) +
                     "x" + std::to_string(h) + " I420 image");
  }
  const std::int64_t pts =
      av_rescale_q(t_ns - m.time_origin_ns, AVRational{1, 1000000000}, m.enc->time_base);
  if (m.last_pts != AV_NOPTS_VALUE && pts <= m.last_pts) {
    throw VideoError(path_.string() + ": frame " + std::to_string(frames_written_) + " at " +
                     std::to_string(t_ns) + " ns is not after the previous frame");
  }
  AVFrame* f = m.frame.get();
  av_frame_unref(m.wrapped.get());
  if (m.layout == PixelLayout::kI420 && m.encoder_copies_input &&
      wrap_i420(in, w, h, m.pix_fmt, m.wrapped.get())) {
    f = m.wrapped.get();
  } else if (av_frame_make_writable(f) < 0) {
    throw VideoError("out of memory (av_frame_make_writable)");
  } else if (m.layout == PixelLayout::kI420) {
    std::uint8_t* src[4] = {};
    int src_ls[4] = {};
    cv::Mat& mut = const_cast<cv::Mat&>(in);  // read only
    i420_planes(mut, w, h, src, src_ls);
    const int es = deep ? 2 : 1;
    copy_plane(src[0], src_ls[0], f->data[0], f->linesize[0], w * es, h);
    copy_plane(src[1], src_ls[1], f->data[1], f->linesize[1], (w / 2) * es, h / 2);
    copy_plane(src[2], src_ls[2], f->data[2], f->linesize[2], (w / 2) * es, h / 2);
  } else {
    m.sws.reset(sws_getCachedContext(m.sws.release(), w, h, AV_PIX_FMT_BGR24, w, h, m.pix_fmt,
                                     SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!m.sws) {
      throw VideoError(path_.string() + ": cannot set up the colour conversion");
    }
    const int* coef = sws_getCoefficients(m.sws_colorspace);
    sws_setColorspaceDetails(m.sws.get(), coef, 1, coef, m.sws_range, 0, 1 << 16, 1 << 16);
    const std::uint8_t* src[4] = {in.data, nullptr, nullptr, nullptr};
    const int src_ls[4] = {static_cast<int>(in.step[0]), 0, 0, 0};
    sws_scale(m.sws.get(), src, src_ls, 0, h, f->data, f->linesize);
  }
  f->pts = pts;
  m.last_pts = pts;
  m.sent_pts.push_back(pts);
  const int err = avcodec_send_frame(m.enc.get(), f);
  if (err < 0) {
    throw VideoError(path_.string() + ": encoder " + encoder_name_ + " refused frame " +
                     std::to_string(frames_written_) + " (" + av::error_string(err) + ")");
  }
  drain_encoder(m, path_);
  av_frame_unref(m.wrapped.get());  // the caller's Mat is its own again
  pump_copied(m, path_, t_ns - m.time_origin_ns);
  ++frames_written_;
}

void VideoWriter::close() {
  if (closed_) {
    return;
  }
  Impl& m = *impl_;
  closed_ = true;
  if (frames_written_ == 0) {
    m.file->discard();
    throw VideoError(path_.string() + ": no frames were written; nothing was saved");
  }
  int err = avcodec_send_frame(m.enc.get(), nullptr);
  if (err < 0 && err != AVERROR_EOF) {
    throw VideoError(path_.string() + ": flushing the encoder failed (" + av::error_string(err) +
                     ")");
  }
  drain_encoder(m, path_);
  pump_copied(m, path_, -1);
  err = av_write_trailer(m.oc);
  avio_flush(m.io);
  if (err < 0 || m.io_errno || m.io->error < 0) {
    write_failed(m, path_, "writing the end of the file failed", err < 0 ? err : m.io->error);
  }
  m.file->commit();
}

}  // namespace dvs::video
