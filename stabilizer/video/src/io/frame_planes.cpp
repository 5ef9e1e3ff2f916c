#include "io/frame_planes.hpp"

#include <cstring>

#include "dvs/video/video_io.hpp"

namespace dvs::video::av {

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

}  // namespace dvs::video::av
