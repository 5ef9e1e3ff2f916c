#include <opencv2/imgproc.hpp>

#include "dvs/video/pipeline/side_outputs.hpp"

namespace dvs::video::pipeline {

SideBySideOutput::SideBySideOutput(const std::filesystem::path& path, cv::Size frame, double fps,
                                   const EncodeOptions& encode, bool widen_input)
    : frame_(frame),
      half_w_(frame.width / 2 / 2 * 2),
      half_h_(frame.height / 2 / 2 * 2),
      widen_input_(widen_input) {
  if (path.empty())
    return;
  if (half_w_ < 2 || half_h_ < 2) {
    throw VideoError(path.string() + ": the video is too small for a side by side");
  }
  writer_.emplace(path, cv::Size(2 * half_w_, half_h_), fps, encode);
}

void SideBySideOutput::write(const I420Planes& in, const cv::Mat& out, std::int64_t pts_ns) {
  I420Planes pi = in;
  if (widen_input_) {
    for (cv::Mat* plane : {&pi.y, &pi.u, &pi.v}) {
      cv::Mat deep;
      plane->convertTo(deep, CV_16U, 4.0);
      *plane = deep;
    }
  }
  const cv::Size size(2 * half_w_, half_h_);
  both_.create(size.height * 3 / 2, size.width, out.type());
  I420Planes b = i420_planes_of(both_, size);
  const I420Planes po = i420_planes_of(out, frame_);
  const int hw = half_w_;
  const int hh = half_h_;
  cv::Mat bl = b.y(cv::Rect(0, 0, hw, hh)), br = b.y(cv::Rect(hw, 0, hw, hh));
  cv::resize(pi.y, bl, bl.size(), 0, 0, cv::INTER_AREA);
  cv::resize(po.y, br, br.size(), 0, 0, cv::INTER_AREA);
  for (int c = 0; c < 2; ++c) {
    cv::Mat& dst = c == 0 ? b.u : b.v;
    cv::Mat l = dst(cv::Rect(0, 0, hw / 2, hh / 2)), r = dst(cv::Rect(hw / 2, 0, hw / 2, hh / 2));
    cv::resize(c == 0 ? pi.u : pi.v, l, l.size(), 0, 0, cv::INTER_AREA);
    cv::resize(c == 0 ? po.u : po.v, r, r.size(), 0, 0, cv::INTER_AREA);
  }
  writer_->write(both_, pts_ns);
}

void SideBySideOutput::close() {
  if (writer_)
    writer_->close();
}

}  // namespace dvs::video::pipeline
