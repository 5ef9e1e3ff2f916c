#include "dvs/video/mesh_render.hpp"

#include "dvs/engine/simd/dispatch.hpp"
#include "warp_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace dvs::video {

void WarpGrid::validate() const {
  if (cols < 2 || rows < 2) {
    throw std::invalid_argument("warp grid needs at least 2x2 vertices, got " +
                                std::to_string(cols) + "x" + std::to_string(rows));
  }
  const auto n = static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows);
  if (x.size() != n || y.size() != n) {
    throw std::invalid_argument("warp grid arrays hold " + std::to_string(x.size()) + " and " +
                                std::to_string(y.size()) + " values, expected " +
                                std::to_string(n));
  }
  if (frame.width < 2 || frame.height < 2) {
    throw std::invalid_argument("warp grid frame must be at least 2x2 pixels");
  }
}

namespace {
double extent(int pixels, GridSpan span) {
  return span == GridSpan::kPixelCentres ? pixels - 1.0 : static_cast<double>(pixels);
}
}  // namespace

double grid_vertex_x(const WarpGrid& g, int j) {
  return static_cast<double>(j) * extent(g.frame.width, g.span) / (g.cols - 1);
}
double grid_vertex_y(const WarpGrid& g, int i) {
  return static_cast<double>(i) * extent(g.frame.height, g.span) / (g.rows - 1);
}

WarpGrid homography_grid(const cv::Matx33d& h, int cols, int rows, cv::Size frame, GridSpan span) {
  if (cols < 2 || rows < 2) {
    throw std::invalid_argument("warp grid needs at least 2x2 vertices");
  }
  WarpGrid g;
  g.cols = cols;
  g.rows = rows;
  g.frame = frame;
  g.span = span;
  g.x.resize(static_cast<std::size_t>(cols) * rows);
  g.y.resize(g.x.size());
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double u = grid_vertex_x(g, j);
      const double v = grid_vertex_y(g, i);
      const double w = h(2, 0) * u + h(2, 1) * v + h(2, 2);
      const std::size_t k = static_cast<std::size_t>(i) * cols + j;
      g.x[k] = static_cast<float>((h(0, 0) * u + h(0, 1) * v + h(0, 2)) / w);
      g.y[k] = static_cast<float>((h(1, 0) * u + h(1, 1) * v + h(1, 2)) / w);
    }
  }
  g.validate();
  return g;
}

WarpGrid identity_grid(int cols, int rows, cv::Size frame, GridSpan span) {
  return homography_grid(cv::Matx33d::eye(), cols, rows, frame, span);
}

MeshRenderer::MeshRenderer(cv::Size output_size, RenderOptions options)
    : size_(output_size), options_(options) {
  if (output_size.width < 2 || output_size.height < 2) {
    throw std::invalid_argument("render output must be at least 2x2 pixels");
  }
  if (!(options.zoom > 0.0) || !std::isfinite(options.zoom)) {
    throw std::invalid_argument("render zoom must be positive, got " +
                                std::to_string(options.zoom));
  }
  map_.create(size_, CV_32FC2);
}

void MeshRenderer::prepare_weights(const WarpGrid& grid) {
  if (grid.cols == weights_cols_ && grid.rows == weights_rows_ && grid.span == weights_span_) {
    return;
  }
  // Output pixel p shows virtual pixel c + (p - c) / zoom; find its cell in the vertex grid.
  auto fill = [&](int n_pixels, int n_vertices, std::vector<int>& cell, std::vector<float>& w) {
    cell.resize(n_pixels);
    w.resize(n_pixels);
    const double c = 0.5 * (n_pixels - 1);
    const double spacing = extent(n_pixels, grid.span) / (n_vertices - 1);
    for (int p = 0; p < n_pixels; ++p) {
      const double virt = c + (p - c) / options_.zoom;
      const double g = virt / spacing;
      const int k = std::clamp(static_cast<int>(std::floor(g)), 0, n_vertices - 2);
      cell[p] = k;
      // Weights outside [0, 1] extrapolate the border cells linearly (zoom < 1).
      w[p] = static_cast<float>(g - k);
    }
  };
  fill(size_.width, grid.cols, col_cell_, col_weight_);
  // Cells are in column order (the virtual position grows with the output column).
  col_cell_begin_.resize(grid.cols);
  for (int c = 0; c < grid.cols; ++c) {
    col_cell_begin_[c] = static_cast<int>(std::lower_bound(col_cell_.begin(), col_cell_.end(), c) -
                                          col_cell_.begin());
  }
  fill(size_.height, grid.rows, row_cell_, row_weight_);
  weights_cols_ = grid.cols;
  weights_rows_ = grid.rows;
  weights_span_ = grid.span;
}

void MeshRenderer::prepare(const WarpGrid& grid) {
  grid.validate();
  if (grid.frame != size_) {
    throw std::invalid_argument("warp grid spans " + std::to_string(grid.frame.width) + "x" +
                                std::to_string(grid.frame.height) + " but the renderer outputs " +
                                std::to_string(size_.width) + "x" + std::to_string(size_.height));
  }
  prepare_weights(grid);
}

void MeshRenderer::grid_row(const WarpGrid& grid, int yo, float* vx, float* vy) const {
  const int cols = grid.cols;
  const int i = row_cell_[yo];
  const float b = row_weight_[yo];
  const float* x0 = grid.x.data() + static_cast<std::size_t>(i) * cols;
  const float* y0 = grid.y.data() + static_cast<std::size_t>(i) * cols;
  for (int j = 0; j < cols; ++j) {
    vx[j] = x0[j] + b * (x0[j + cols] - x0[j]);
    vy[j] = y0[j] + b * (y0[j + cols] - y0[j]);
  }
}

void MeshRenderer::fill_map_rows(const WarpGrid& grid, int y0, int y1, cv::Mat& rows) const {
  if (grid.cols != weights_cols_ || grid.rows != weights_rows_ || grid.span != weights_span_ ||
      y0 < 0 || y1 > size_.height || y0 >= y1) {
    throw std::invalid_argument("fill_map_rows: prepare() the grid first, rows within the frame");
  }
  rows.create(y1 - y0, size_.width, CV_32FC2);
  const int cols = grid.cols;
  // The grid row interpolated at this output row (a mesh has a dozen columns: on the stack).
  constexpr int kStackCols = 64;
  float stack_x[kStackCols], stack_y[kStackCols];
  std::vector<float> heap_x, heap_y;
  float* row_x = stack_x;
  float* row_y = stack_y;
  if (cols > kStackCols) {
    heap_x.resize(cols);
    heap_y.resize(cols);
    row_x = heap_x.data();
    row_y = heap_y.data();
  }
  for (int yo = y0; yo < y1; ++yo) {
    grid_row(grid, yo, row_x, row_y);
    auto* out = rows.ptr<cv::Vec2f>(yo - y0);
    for (int xo = 0; xo < size_.width; ++xo) {
      const int j = col_cell_[xo];
      const float a = col_weight_[xo];
      out[xo][0] = row_x[j] + a * (row_x[j + 1] - row_x[j]);
      out[xo][1] = row_y[j] + a * (row_y[j + 1] - row_y[j]);
    }
  }
}

bool plane_warp_is_vectorized(simd::Level level) {
  return level == simd::Level::kAvx2Fma || level == simd::Level::kAvx512;
}

template <class RowWarp>
void MeshRenderer::warp_rows_with(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output,
                                  int y0, int y1, RowWarp&& row_warp) const {
  if (grid.cols != weights_cols_ || grid.rows != weights_rows_ || grid.span != weights_span_ ||
      y0 < 0 || y1 > size_.height || y0 > y1) {
    throw std::invalid_argument("warp_rows: prepare() the grid first, rows within the frame");
  }
  if (options_.interpolation != cv::INTER_LINEAR || options_.border_mode != cv::BORDER_CONSTANT) {
    throw std::invalid_argument("warp_rows: bilinear sampling with a constant border only");
  }
  if (input.channels() != 1 || (input.depth() != CV_8U && input.depth() != CV_16U) ||
      output.type() != input.type() || output.size() != size_ || input.empty()) {
    throw std::invalid_argument(
        "warp_rows: one-channel 8- or 16-bit planes of one type, the output " +
        std::to_string(size_.width) + "x" + std::to_string(size_.height));
  }
  const bool deep = input.depth() == CV_16U;
  const double border = options_.border_value[0];
  const int max_sample = deep ? 65535 : 255;
  const warp_kernels::SourcePlane plane{
      input.data, static_cast<std::ptrdiff_t>(input.step[0]), input.cols, input.rows,
      static_cast<int>(std::clamp(std::lround(border), 0L, static_cast<long>(max_sample)))};
  const int cols = grid.cols;
  std::vector<float> scratch(2 * static_cast<std::size_t>(size_.width + cols));
  float* sx = scratch.data();
  float* sy = sx + size_.width;
  float* vx = sy + size_.width;
  float* vy = vx + cols;
  for (int yo = y0; yo < y1; ++yo) {
    grid_row(grid, yo, vx, vy);
    const warp_kernels::RowGeometry g{vx, vy, col_cell_begin_.data(), cols - 1, col_weight_.data()};
    row_warp(g, plane, sx, sy, output.ptr(yo), deep);
  }
}

void MeshRenderer::warp_rows(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output, int y0,
                             int y1, simd::Level level) const {
  simd::with_level(level, [&](auto l) {
    using K = warp_kernels::Warp<decltype(l)::value>;
    warp_rows_with(grid, input, output, y0, y1,
                   [&](const warp_kernels::RowGeometry& g, const warp_kernels::SourcePlane& p,
                       float* sx, float* sy, uchar* out, bool deep) {
                     K::row_coords(g, sx, sy);
                     const int n = size_.width;
                     if (deep) {
                       K::sample_u16(p, sx, sy, n, reinterpret_cast<std::uint16_t*>(out));
                     } else {
                       K::sample_u8(p, sx, sy, n, out);
                     }
                   });
  });
}

void MeshRenderer::warp_rows_reference(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output,
                                       int y0, int y1) const {
  warp_rows_with(grid, input, output, y0, y1,
                 [&](const warp_kernels::RowGeometry& g, const warp_kernels::SourcePlane& p,
                     float* sx, float* sy, uchar* out, bool deep) {
                   warp_kernels::row_coords_reference(g, sx, sy);
                   const int n = size_.width;
                   if (deep) {
                     warp_kernels::sample_u16_reference(p, sx, sy, n,
                                                        reinterpret_cast<std::uint16_t*>(out));
                   } else {
                     warp_kernels::sample_u8_reference(p, sx, sy, n, out);
                   }
                 });
}

void MeshRenderer::build_map(const WarpGrid& grid) {
  prepare(grid);
  fill_map_rows(grid, 0, size_.height, map_);
  if (options_.fixed_point_map) {
    cv::convertMaps(map_, cv::noArray(), map_fixed_xy_, map_fixed_frac_, CV_16SC2);
  }
}

void MeshRenderer::remap(const cv::Mat& input, cv::Mat& output) {
  if (input.empty()) {
    throw std::invalid_argument("render: empty input frame");
  }
  if (options_.fixed_point_map && options_.interpolation != cv::INTER_NEAREST) {
    cv::remap(input, output, map_fixed_xy_, map_fixed_frac_, options_.interpolation,
              options_.border_mode, options_.border_value);
  } else {
    cv::remap(input, output, map_, cv::noArray(), options_.interpolation, options_.border_mode,
              options_.border_value);
  }
}

}  // namespace dvs::video
