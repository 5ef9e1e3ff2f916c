#include "dvs/video/video_io.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <iterator>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <system_error>

#include "av_util.hpp"
#include "decoder_frame_pool.hpp"
#include "image_codec.hpp"

namespace dvs::video {

namespace fs = std::filesystem;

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

int sws_colorspace(AVColorSpace spc) {
  switch (spc) {
    case AVCOL_SPC_BT709:
      return SWS_CS_ITU709;
    case AVCOL_SPC_FCC:
      return SWS_CS_FCC;
    case AVCOL_SPC_BT470BG:
      return SWS_CS_ITU601;
    case AVCOL_SPC_SMPTE240M:
      return SWS_CS_SMPTE240M;
    case AVCOL_SPC_BT2020_NCL:
    case AVCOL_SPC_BT2020_CL:
      return SWS_CS_BT2020;
    default:
      return SWS_CS_DEFAULT;
  }
}

// Y, U, V plane pointers / line sizes of an I420 Mat (see PixelLayout::kI420).
void i420_planes(cv::Mat& m, int w, int h, std::uint8_t* data[4], int linesize[4]) {
  const int es = static_cast<int>(m.elemSize1());
  data[0] = m.data;
  data[1] = m.data + static_cast<std::size_t>(w) * h * es;
  data[2] = data[1] + static_cast<std::size_t>(w / 2) * (h / 2) * es;
  data[3] = nullptr;
  linesize[0] = w * es;
  linesize[1] = linesize[2] = (w / 2) * es;
  linesize[3] = 0;
}

void copy_plane(const std::uint8_t* src, int src_step, std::uint8_t* dst, int dst_step, int bytes,
                int rows) {
  for (int r = 0; r < rows; ++r) {
    std::memcpy(dst + static_cast<std::ptrdiff_t>(r) * dst_step,
                src + static_cast<std::ptrdiff_t>(r) * src_step, static_cast<std::size_t>(bytes));
  }
}

// Points `f` at the planes of `m` (a continuous I420 Mat) without copying them. The frame owns a
// reference to `m`'s data, released when the encoder lets go of the frame. False (and `f`
// untouched) when a plane or line is not aligned as FFmpeg's own buffers are, since FFmpeg's
// SIMD code may assume that alignment.
bool wrap_i420(const cv::Mat& m, int w, int h, AVPixelFormat fmt, AVFrame* f) {
  std::uint8_t* data[4] = {};
  int linesize[4] = {};
  i420_planes(const_cast<cv::Mat&>(m), w, h, data, linesize);  // read only
  constexpr std::uintptr_t kAlign = 64;
  for (int i = 0; i < 3; ++i) {
    if (reinterpret_cast<std::uintptr_t>(data[i]) % kAlign != 0 ||
        static_cast<std::uintptr_t>(linesize[i]) % kAlign != 0) {
      return false;
    }
  }
  auto* owner = new cv::Mat(m);
  AVBufferRef* buf = av_buffer_create(
      m.data, m.total() * m.elemSize(),
      [](void* opaque, std::uint8_t*) { delete static_cast<cv::Mat*>(opaque); }, owner,
      AV_BUFFER_FLAG_READONLY);
  if (!buf) {
    delete owner;
    throw VideoError("out of memory (av_buffer_create)");
  }
  f->buf[0] = buf;
  for (int i = 0; i < 4; ++i) {
    f->data[i] = data[i];
    f->linesize[i] = linesize[i];
  }
  f->format = fmt;
  f->width = w;
  f->height = h;
  return true;
}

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

// ---------------------------------------------------------------------------------------------
// BgrConverter

struct BgrConverter::Impl {
  int width = 0;
  int height = 0;
  AVPixelFormat src_fmt = AV_PIX_FMT_YUV420P;
  AVPixelFormat src_fmt_deep = AV_PIX_FMT_YUV420P10LE;
  int colorspace = SWS_CS_DEFAULT;
  int range = 0;
  av::Sws sws;
  AVPixelFormat sws_fmt = AV_PIX_FMT_NONE;
};

BgrConverter::BgrConverter(const VideoInfo& info) : impl_(std::make_unique<Impl>()) {
  impl_->width = info.width;
  impl_->height = info.height;
  impl_->src_fmt = info.pix_fmt == "yuvj420p" ? AV_PIX_FMT_YUVJ420P : AV_PIX_FMT_YUV420P;
  impl_->colorspace = sws_colorspace(static_cast<AVColorSpace>(info.color_space));
  impl_->range = info.full_range ? 1 : 0;
}

BgrConverter::~BgrConverter() = default;

void BgrConverter::convert(const cv::Mat& i420, cv::Mat& bgr) {
  Impl& m = *impl_;
  const int w = m.width;
  const int h = m.height;
  const bool deep = i420.depth() == CV_16U;
  if (i420.cols != w || i420.rows != h * 3 / 2 || i420.channels() != 1 || !i420.isContinuous()) {
    throw VideoError("BgrConverter: expected a continuous " + std::to_string(w) + "x" +
                     std::to_string(h) + " I420 frame");
  }
  const AVPixelFormat fmt = deep ? m.src_fmt_deep : m.src_fmt;
  if (!m.sws || m.sws_fmt != fmt) {
    m.sws.reset(
        sws_getContext(w, h, fmt, w, h, AV_PIX_FMT_BGR24, SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!m.sws) {
      throw VideoError("BgrConverter: cannot set up the conversion");
    }
    const int* coef = sws_getCoefficients(m.colorspace);
    sws_setColorspaceDetails(m.sws.get(), coef, m.range, coef, 1, 0, 1 << 16, 1 << 16);
    m.sws_fmt = fmt;
  }
  std::uint8_t* src[4] = {};
  int src_ls[4] = {};
  i420_planes(const_cast<cv::Mat&>(i420), w, h, src, src_ls);  // read only
  bgr.create(h, w, CV_8UC3);
  std::uint8_t* dst[4] = {bgr.data, nullptr, nullptr, nullptr};
  const int dst_ls[4] = {static_cast<int>(bgr.step[0]), 0, 0, 0};
  sws_scale(m.sws.get(), src, src_ls, 0, h, dst, dst_ls);
}

// ---------------------------------------------------------------------------------------------
// Codecs

Codec parse_codec(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "mp4v" || lower == "mpeg4") {
    return Codec::kMp4v;
  }
  if (lower == "h264" || lower == "avc1" || lower == "avc" || lower == "x264" ||
      lower == "libx264") {
    return Codec::kH264;
  }
  if (lower == "hevc" || lower == "h265" || lower == "x265" || lower == "libx265" ||
      lower == "hvc1") {
    return Codec::kHevc;
  }
  throw std::invalid_argument("unknown codec '" + name + "' (expected h264, hevc or mp4v)");
}

std::string codec_name(Codec codec) {
  switch (codec) {
    case Codec::kMp4v:
      return "mp4v";
    case Codec::kH264:
      return "h264";
    case Codec::kHevc:
      return "hevc";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// VideoWriter

namespace {

const char* encoder_for(Codec c) {
  switch (c) {
    case Codec::kMp4v:
      return "mpeg4";
    case Codec::kH264:
      return "libx264";
    case Codec::kHevc:
      return "libx265";
  }
  return "";
}

// Everything about an output that can be checked without creating it: the folder and the
// overwrite policy, the container from the extension, the encoder, the pixel format, the preset
// and the CRF. Throws VideoError or core::OutputError (core::OutputRefused for an existing file)
// naming the cause.
struct EncoderChoice {
  const AVOutputFormat* ofmt = nullptr;
  const AVCodec* codec = nullptr;
  AVPixelFormat pix_fmt = AV_PIX_FMT_YUV420P;
};

const char* const kPresets[] = {"ultrafast", "superfast", "veryfast", "faster",   "fast",
                                "medium",    "slow",      "slower",   "veryslow", "placebo"};

EncoderChoice choose_encoder(const fs::path& path, const EncodeOptions& options) {
  av::quiet_logs();
  core::check_output_target(path, options.overwrite);
  EncoderChoice c;
  if (path.extension().empty()) {
    throw VideoError(path.string() +
                     ": no extension to choose the container by (e.g. .mp4, .mov, .mkv)");
  }
  c.ofmt = av_guess_format(nullptr, path.filename().c_str(), nullptr);
  if (!c.ofmt || c.ofmt->video_codec == AV_CODEC_ID_NONE) {
    throw VideoError(path.string() + ": unknown video container for the extension '" +
                     path.extension().string() + "' (use .mp4, .mov, .mkv)");
  }
  const char* enc_name = encoder_for(options.codec);
  c.codec = avcodec_find_encoder_by_name(enc_name);
  if (!c.codec) {
    throw VideoError(path.string() + ": encoder " + std::string(enc_name) +
                     " is missing from this FFmpeg build (codec " + codec_name(options.codec) +
                     ")");
  }
  if (avformat_query_codec(c.ofmt, c.codec->id, FF_COMPLIANCE_NORMAL) == 0) {
    throw VideoError(path.string() + ": the " + c.ofmt->name + " container cannot hold " +
                     codec_name(options.codec) + " video");
  }
  const std::string want = options.pix_fmt.empty() ? std::string("yuv420p") : options.pix_fmt;
  c.pix_fmt = av_get_pix_fmt(want.c_str());
  if (c.pix_fmt != AV_PIX_FMT_YUV420P && c.pix_fmt != AV_PIX_FMT_YUV420P10LE) {
    throw VideoError(path.string() + ": pixel format '" + want +
                     "' is not supported (yuv420p or yuv420p10le)");
  }
  bool supported = c.codec->pix_fmts == nullptr;
  for (const AVPixelFormat* p = c.codec->pix_fmts; p && *p != AV_PIX_FMT_NONE; ++p) {
    supported = supported || *p == c.pix_fmt;
  }
  if (!supported) {
    throw VideoError(path.string() + ": encoder " + enc_name + " cannot encode " + want);
  }
  if (options.codec == Codec::kMp4v && (!options.preset.empty() || options.crf >= 0)) {
    // MPEG-4 part 2 has a fixed quantiser or a bit rate: a CRF or preset would be ignored.
    throw VideoError(path.string() + ": " +
                     (options.crf >= 0 ? "a CRF (--crf " + std::to_string(options.crf) + ")"
                                       : "a preset (--preset " + options.preset + ")") +
                     " does not apply to the mp4v encoder (MPEG-4 part 2: a fixed quantiser, or "
                     "--bitrate); use --codec h264 or hevc, or drop it");
  }
  if (options.codec != Codec::kMp4v) {
    const std::string preset = options.preset.empty() ? std::string("veryfast") : options.preset;
    if (std::find(std::begin(kPresets), std::end(kPresets), preset) == std::end(kPresets)) {
      throw VideoError(path.string() + ": unknown " + enc_name + " preset '" + preset +
                       "' (ultrafast, superfast, veryfast, faster, fast, medium, slow, slower, "
                       "veryslow, placebo)");
    }
  }
  if (options.crf > 51) {
    throw VideoError(path.string() + ": CRF must be 0..51, got " + std::to_string(options.crf));
  }
  return c;
}

// Quality: mpeg4 at a fixed quantizer (or a bitrate), x264/x265 at a CRF (or a bitrate) and a
// preset.
void set_encoder_quality(AVCodecContext* c, const fs::path& path, const EncodeOptions& options,
                         const char* enc_name) {
  if (options.codec == Codec::kMp4v) {
    if (options.bitrate > 0) {
      c->bit_rate = options.bitrate;
    } else {
      c->flags |= AV_CODEC_FLAG_QSCALE;
      c->global_quality = FF_QP2LAMBDA * 3;
    }
    c->gop_size = 12;
  } else {
    const std::string preset = options.preset.empty() ? std::string("veryfast") : options.preset;
    if (av_opt_set(c->priv_data, "preset", preset.c_str(), 0) < 0) {
      throw VideoError(path.string() + ": " + enc_name + " has no preset '" + preset + "'");
    }
    if (options.bitrate > 0) {
      c->bit_rate = options.bitrate;
    } else {
      const int crf = options.crf >= 0 ? options.crf : (options.codec == Codec::kHevc ? 24 : 20);
      if (crf > 51) {
        throw VideoError(path.string() + ": --crf must be 0..51, got " + std::to_string(crf));
      }
      av_opt_set(c->priv_data, "crf", std::to_string(crf).c_str(), 0);
    }
    if (options.codec == Codec::kHevc) {
      av_opt_set(c->priv_data, "x265-params", "log-level=error", 0);
    }
  }
}

// The source video's tags, disposition and rotation (display matrix) onto the output video.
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

}  // namespace

void check_video_output(const fs::path& path, const EncodeOptions& options) {
  choose_encoder(path, options);
}

std::string rotation_dropped_by(const fs::path& path, int rotation_deg) {
  if (rotation_deg == 0)
    return {};
  const AVOutputFormat* f = av_guess_format(nullptr, path.filename().c_str(), nullptr);
  if (!f)
    return {};
  // Of FFmpeg's muxers only the MOV family writes the display matrix (the track header's);
  // Matroska stores none in FFmpeg 5.1.
  const std::string name = f->name;
  for (const char* keeps : {"mov", "mp4", "ipod", "ismv", "3gp", "3g2", "psp", "f4v"}) {
    if (name == keeps)
      return {};
  }
  return path.string() + ": the " + name +
         " container does not keep the input's rotation tag (display matrix): players will show "
         "the frames as stored, unrotated; use .mp4 or .mov to keep it";
}

std::string rotation_dropped_by(const fs::path& path, int rotation_deg) {
  if (rotation_deg == 0)
    return {};
  const AVOutputFormat* f = av_guess_format(nullptr, path.filename().c_str(), nullptr);
  if (!f)
    return {};
  // Of FFmpeg's muxers only the MOV family writes the display matrix (the track header's);
  // Matroska stores none in FFmpeg 5.1.
  const std::string name = f->name;
  for (const char* keeps : {"mov", "mp4", "ipod", "ismv", "3gp", "3g2", "psp", "f4v"}) {
    if (name == keeps)
      return {};
  }
  return path.string() + ": the " + name + " container does not keep the input's rotation tag (" +
         std::to_string(rotation_deg) +
         " deg): players will show the frames as stored, unrotated; use .mp4 or .mov to keep it";
}

namespace {}  // namespace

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

  static int write_cb(void* opaque,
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

  static std::int64_t seek_cb(void* opaque, std::int64_t offset, int whence) {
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
  void open_container(const fs::path& path, const AVOutputFormat* ofmt, core::Overwrite overwrite) {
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

  // The source's other streams, set up to be copied with their times from the first frame
  // written. Returns how many; `notes` says which were left out and why.
  int add_copied_streams(const fs::path& path, const EncodeOptions& options,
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
        notes.push_back(what + " of " + options.copy_from.string() + " left out: the " +
                        ofmt->name + " container cannot hold it");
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
};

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

namespace {

[[noreturn]] void write_failed(const VideoWriter::Impl& m, const fs::path& path,
                               const std::string& what, int err) {
  throw VideoError(path.string() + ": " + what + " (" +
                   (m.io_errno ? std::error_code(m.io_errno, std::generic_category()).message()
                               : av::error_string(err)) +
                   ")");
}

// Copies source packets up to `until_ns` on the output clock (all of them when negative).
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
