#include "dvs/video/pipeline/render_stage.hpp"

#include <utility>

namespace dvs::video::pipeline {

namespace {
// Black outside the crop: Y at the range's black, chroma at its middle.
RenderOptions luma_options(const RenderFormat& f) {
  RenderOptions o;
  o.border_value = cv::Scalar::all((f.full_range ? 0.0 : 16.0) * (f.deep_in ? 4.0 : 1.0));
  return o;
}
RenderOptions chroma_options(const RenderFormat& f) {
  RenderOptions o;
  o.border_value = cv::Scalar::all(128.0 * (f.deep_in ? 4.0 : 1.0));
  return o;
}
}  // namespace

RenderStage::RenderStage(cv::Size frame, int mesh_rows, int mesh_cols, const RenderFormat& format,
                         FramePool& pool, double& seconds)
    : format_(format),
      pool_(pool),
      seconds_(seconds),
      warp_(frame, luma_options(format), chroma_options(format)) {
  grid_.cols = mesh_cols;
  grid_.rows = mesh_rows;
  grid_.frame = frame;
  grid_.span = GridSpan::kFrameEdges;
}

RenderedFrame RenderStage::render(MeshedFrame& r) {
  const auto t0 = Clock::now();
  grid_.x = std::move(r.x);
  grid_.y = std::move(r.y);
  RenderedFrame e;
  e.pts_ns = r.pts_ns;
  e.out = pool_.take();
  warp_.render(grid_, r.in, e.out);
  if (format_.deep_out && !format_.deep_in) {
    e.out.convertTo(e.out, CV_16U, 4.0);
  }
  if (format_.keep_input) {
    e.in = std::move(r.in);
  }
  seconds_ += since(t0);
  return e;
}

void RenderStage::run(BoundedQueue<MeshedFrame>& in, BoundedQueue<RenderedFrame>& out) {
  struct CloseOnExit {
    BoundedQueue<RenderedFrame>& q;
    ~CloseOnExit() { q.close(); }
  } close_out{out};
  try {
    while (auto r = in.pop()) {
      if (!out.push(render(*r)))
        break;
    }
  } catch (...) {
    in.close();  // the stabilize stage's pushes stop blocking
    throw;
  }
}

}  // namespace dvs::video::pipeline
