#include "image_codec.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <string>
#include <system_error>

#include "av_util.hpp"

namespace dvs::video {
namespace fs = std::filesystem;
namespace {

// The first frame of `fmt`'s first video stream, or null when it has none that decodes.
av::Frame decode_first_frame(AVFormatContext* fmt) {
  const int vi = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (vi < 0) {
    return nullptr;
  }
  const AVCodec* codec = avcodec_find_decoder(fmt->streams[vi]->codecpar->codec_id);
  if (!codec) {
    return nullptr;
  }
  av::CodecContext dec(avcodec_alloc_context3(codec));
  if (!dec || avcodec_parameters_to_context(dec.get(), fmt->streams[vi]->codecpar) < 0) {
    return nullptr;
  }
  dec->thread_count = 1;
  // A damaged file is an error, not a concealed picture.
  dec->err_recognition |= AV_EF_EXPLODE;
  if (avcodec_open2(dec.get(), codec, nullptr) < 0) {
    return nullptr;
  }
  av::Packet pkt = av::make_packet();
  av::Frame frame = av::make_frame();
  bool flushed = false;
  for (;;) {
    const int got = avcodec_receive_frame(dec.get(), frame.get());
    if (got == 0) {
      return frame->decode_error_flags || (frame->flags & AV_FRAME_FLAG_CORRUPT) ? nullptr
                                                                                 : std::move(frame);
    }
    if (got != AVERROR(EAGAIN) || flushed) {
      return nullptr;
    }
    const int read = av_read_frame(fmt, pkt.get());
    if (read < 0) {
      avcodec_send_packet(dec.get(), nullptr);
      flushed = true;
      continue;
    }
    if (pkt->stream_index == vi) {
      avcodec_send_packet(dec.get(), pkt.get());
    }
    av_packet_unref(pkt.get());
  }
}

cv::Mat to_bgr(const AVFrame& f) {
  const auto fmt = static_cast<AVPixelFormat>(f.format);
  const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(fmt);
  av::Sws sws(sws_getContext(f.width, f.height, fmt, f.width, f.height, AV_PIX_FMT_BGR24,
                             SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, nullptr, nullptr,
                             nullptr));
  if (!d || !sws) {
    return {};
  }
  // Gray and RGB samples span the full range; YUV says which it uses (JPEG's is full).
  const bool yuv = !(d->flags & AV_PIX_FMT_FLAG_RGB) && d->nb_components >= 3;
  const bool full =
      !yuv || f.color_range == AVCOL_RANGE_JPEG || std::strstr(d->name, "yuvj") == d->name;
  const int* coefficients = sws_getCoefficients(SWS_CS_DEFAULT);
  sws_setColorspaceDetails(sws.get(), coefficients, full ? 1 : 0, coefficients, 1, 0, 1 << 16,
                           1 << 16);
  cv::Mat bgr(f.height, f.width, CV_8UC3);
  std::uint8_t* dst[4] = {bgr.data, nullptr, nullptr, nullptr};
  const int dst_stride[4] = {static_cast<int>(bgr.step), 0, 0, 0};
  sws_scale(sws.get(), f.data, f.linesize, 0, f.height, dst, dst_stride);
  return bgr;
}

// cv::imread's EXIF rule: tags 2-8 flip and turn the stored pixels upright.
cv::Mat upright(cv::Mat img, int orientation) {
  cv::Mat out;
  switch (orientation) {
    case 2:
      cv::flip(img, out, 1);
      return out;
    case 3:
      cv::flip(img, out, -1);
      return out;
    case 4:
      cv::flip(img, out, 0);
      return out;
    case 5:
      cv::transpose(img, out);
      return out;
    case 6:
      cv::transpose(img, out);
      cv::flip(out, out, 1);
      return out;
    case 7:
      cv::transpose(img, out);
      cv::flip(out, out, -1);
      return out;
    case 8:
      cv::transpose(img, out);
      cv::flip(out, out, 0);
      return out;
    default:
      return img;
  }
}

int exif_orientation(const AVFrame& f) {
  const AVDictionaryEntry* e = av_dict_get(f.metadata, "Orientation", nullptr, 0);
  return e ? std::atoi(e->value) : 1;
}

}  // namespace

cv::Mat read_image_bgr(const fs::path& path) {
  av::quiet_logs();
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw VideoError(path.string() + ": no such image file");
  }
  if (fs::is_directory(path, ec)) {
    throw VideoError(path.string() + ": is a folder, not an image file");
  }
  AVFormatContext* raw = nullptr;
  // A '%' in the name is a character, not an image2 frame-number pattern.
  AVDictionary* options = nullptr;
  av_dict_set(&options, "pattern_type", "none", 0);
  const int err = avformat_open_input(&raw, path.c_str(), nullptr, &options);
  av_dict_free(&options);
  if (err < 0) {
    throw VideoError(path.string() + (err == AVERROR(EACCES) ? ": permission denied"
                                                             : ": cannot be read as an image"));
  }
  av::InputFormat fmt(raw);
  const av::Frame frame = decode_first_frame(fmt.get());
  cv::Mat bgr = frame ? to_bgr(*frame) : cv::Mat();
  if (bgr.empty()) {
    throw VideoError(path.string() + ": cannot be read as an image");
  }
  return upright(bgr, exif_orientation(*frame));
}

bool is_png_path(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png";
}

std::string write_png_bytes(const cv::Mat& bgr) {
  CV_Assert(bgr.type() == CV_8UC3 && !bgr.empty());
  av::quiet_logs();
  const AVCodec* codec = avcodec_find_encoder(AV_CODEC_ID_PNG);
  if (!codec) {
    throw VideoError("this FFmpeg has no PNG encoder");
  }
  av::CodecContext enc(avcodec_alloc_context3(codec));
  enc->width = bgr.cols;
  enc->height = bgr.rows;
  enc->pix_fmt = AV_PIX_FMT_RGB24;
  enc->time_base = AVRational{1, 1};
  if (avcodec_open2(enc.get(), codec, nullptr) < 0) {
    throw VideoError("cannot open FFmpeg's PNG encoder");
  }
  av::Frame frame = av::make_frame();
  frame->format = AV_PIX_FMT_RGB24;
  frame->width = bgr.cols;
  frame->height = bgr.rows;
  if (av_frame_get_buffer(frame.get(), 0) < 0) {
    throw VideoError("out of memory (av_frame_get_buffer)");
  }
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, frame->data[0], static_cast<size_t>(frame->linesize[0]));
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  av::Packet pkt = av::make_packet();
  std::string bytes;
  if (avcodec_send_frame(enc.get(), frame.get()) < 0 ||
      avcodec_send_frame(enc.get(), nullptr) < 0) {
    throw VideoError("the PNG encoder refused the image");
  }
  while (avcodec_receive_packet(enc.get(), pkt.get()) == 0) {
    bytes.append(reinterpret_cast<const char*>(pkt->data), static_cast<std::size_t>(pkt->size));
    av_packet_unref(pkt.get());
  }
  if (bytes.empty()) {
    throw VideoError("the PNG encoder wrote nothing");
  }
  return bytes;
}

}  // namespace dvs::video
