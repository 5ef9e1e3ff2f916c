// I420 frames (8- or 10-bit) to BGR with the stream's colour space and range.
#include <memory>

#include "dvs/video/video_io.hpp"
#include "io/av_util.hpp"
#include "io/frame_planes.hpp"

namespace dvs::video {

using av::i420_planes;
using av::sws_colorspace;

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

}  // namespace dvs::video
