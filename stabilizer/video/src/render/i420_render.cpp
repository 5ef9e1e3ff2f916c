#include "dvs/video/i420_render.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace dvs::video {

namespace {

void check_planes(const I420Planes& in, cv::Size size) {
  const cv::Size chroma(size.width / 2, size.height / 2);
  const int type = in.y.type();
  if (in.y.size() != size || in.u.size() != chroma || in.v.size() != chroma ||
      (type != CV_8UC1 && type != CV_16UC1) || in.u.type() != type || in.v.type() != type) {
    throw std::invalid_argument("I420Renderer: expected " + std::to_string(size.width) + "x" +
                                std::to_string(size.height) +
                                " 4:2:0 planes of 8 or 16 bits, all of one depth");
  }
}

void check_frame(const cv::Mat& in, cv::Size size) {
  if (in.cols != size.width || in.rows != size.height * 3 / 2 || in.channels() != 1 ||
      (in.depth() != CV_8U && in.depth() != CV_16U) || !in.isContinuous()) {
    throw std::invalid_argument("I420Renderer: expected a continuous " +
                                std::to_string(size.width) + "x" + std::to_string(size.height) +
                                " I420 frame of 8 or 16 bits");
  }
}

void remap_with(const cv::Mat& src, cv::Mat dst, const cv::Mat& map, const RenderOptions& o) {
  cv::remap(src, dst, map, cv::noArray(), o.interpolation, o.border_mode, o.border_value);
}

}  // namespace

I420Renderer::I420Renderer(cv::Size frame, const RenderOptions& luma, const RenderOptions& chroma,
                           simd::Level level)
    : size_(frame),
      luma_(frame, luma),
      chroma_({frame.width / 2, frame.height / 2}, chroma),
      level_(level) {
  if (frame.width % 2 || frame.height % 2) {
    throw std::invalid_argument("I420Renderer: 4:2:0 frames need even sizes");
  }
  for (const RenderOptions* o : {&luma, &chroma}) {
    if (o->fixed_point_map || o->interpolation != cv::INTER_LINEAR ||
        o->border_mode != cv::BORDER_CONSTANT) {
      throw std::invalid_argument(
          "I420Renderer: bilinear sampling with a constant border and no fixed-point map only");
    }
  }
  if (!simd::cpu_supports(level)) {
    throw std::invalid_argument("I420Renderer: this CPU cannot run SIMD level " +
                                std::string(simd::level_name(level)));
  }
}

void I420Renderer::chroma_grid(const WarpGrid& grid) {
  // Chroma sample (i, j) covers luma (2i, 2j) and its neighbours: the same mesh in half units.
  chroma_grid_.cols = grid.cols;
  chroma_grid_.rows = grid.rows;
  chroma_grid_.span = grid.span;
  chroma_grid_.frame = {size_.width / 2, size_.height / 2};
  chroma_grid_.x.resize(grid.x.size());
  chroma_grid_.y.resize(grid.y.size());
  for (std::size_t v = 0; v < grid.x.size(); ++v) {
    chroma_grid_.x[v] = 0.5f * grid.x[v];
    chroma_grid_.y[v] = 0.5f * grid.y[v];
  }
}

void I420Renderer::render(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output) {
  check_frame(input, size_);
  render(grid, i420_planes_of(input, size_), output);
}

void I420Renderer::render(const WarpGrid& grid, const I420Planes& in, cv::Mat& output) {
  check_planes(in, size_);
  luma_.prepare(grid);
  chroma_grid(grid);
  chroma_.prepare(chroma_grid_);
  output.create(size_.height * 3 / 2, size_.width, in.y.type());
  if (output.data == in.y.data) {
    throw std::invalid_argument("I420Renderer: the output cannot be the input");
  }
  I420Planes out = i420_planes_of(output, size_);
  const int bands = (size_.height + kBandRows - 1) / kBandRows;
  const bool own_warp = plane_warp_is_vectorized(level_);
  const RenderOptions& lo = luma_.options();
  const RenderOptions& co = chroma_.options();
  // Bands over OpenCV's threads. With the plane warp each row's coordinates are made and used in
  // cache; without it each band's dense map is, then cv::remap (which runs on that thread).
  cv::parallel_for_(
      cv::Range(0, bands),
      [&](const cv::Range& r) {
        cv::Mat luma_map;
        cv::Mat chroma_map;
        for (int b = r.start; b < r.end; ++b) {
          const int y0 = b * kBandRows;
          const int y1 = std::min(size_.height, y0 + kBandRows);
          if (own_warp) {
            luma_.warp_rows(grid, in.y, out.y, y0, y1, level_);
            chroma_.warp_rows(chroma_grid_, in.u, out.u, y0 / 2, y1 / 2, level_);
            chroma_.warp_rows(chroma_grid_, in.v, out.v, y0 / 2, y1 / 2, level_);
            continue;
          }
          luma_.fill_map_rows(grid, y0, y1, luma_map);
          remap_with(in.y, out.y.rowRange(y0, y1), luma_map, lo);
          chroma_.fill_map_rows(chroma_grid_, y0 / 2, y1 / 2, chroma_map);
          remap_with(in.u, out.u.rowRange(y0 / 2, y1 / 2), chroma_map, co);
          remap_with(in.v, out.v.rowRange(y0 / 2, y1 / 2), chroma_map, co);
        }
      },
      std::max(1, cv::getNumThreads()));
}

void I420Renderer::render_reference(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output) {
  check_frame(input, size_);
  output.create(input.rows, input.cols, input.type());
  const I420Planes in = i420_planes_of(input, size_);
  const I420Planes out = i420_planes_of(output, size_);
  luma_.build_map(grid);
  remap_with(in.y, out.y, luma_.dense_map(), luma_.options());
  chroma_grid(grid);
  chroma_.build_map(chroma_grid_);
  remap_with(in.u, out.u, chroma_.dense_map(), chroma_.options());
  remap_with(in.v, out.v, chroma_.dense_map(), chroma_.options());
}

}  // namespace dvs::video
