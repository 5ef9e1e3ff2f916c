#include "dvs/video/i420_planes.hpp"

namespace dvs::video {

I420Planes i420_planes_of(const cv::Mat& m, cv::Size size) {
  const int w = size.width;
  const int h = size.height;
  const std::size_t es = m.elemSize1();
  const int type = m.depth() == CV_16U ? CV_16UC1 : CV_8UC1;
  auto* y = const_cast<uchar*>(m.data);  // the caller decides which planes are written
  uchar* u = y + static_cast<std::size_t>(w) * h * es;
  uchar* v = u + static_cast<std::size_t>(w / 2) * (h / 2) * es;
  I420Planes p;
  p.y = cv::Mat(h, w, type, y, static_cast<std::size_t>(w) * es);
  p.u = cv::Mat(h / 2, w / 2, type, u, static_cast<std::size_t>(w / 2) * es);
  p.v = cv::Mat(h / 2, w / 2, type, v, static_cast<std::size_t>(w / 2) * es);
  return p;
}

}  // namespace dvs::video
