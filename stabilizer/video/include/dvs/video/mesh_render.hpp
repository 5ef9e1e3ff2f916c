#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "dvs/engine/simd/level.hpp"

namespace dvs::video {

// Where the outer vertices of a grid sit. Coordinates are cv::remap's: pixel centres at integers.
enum class GridSpan {
  kPixelCentres,  // vertex (i, j) at x = j (W-1)/(cols-1), y = i (H-1)/(rows-1)
  kFrameEdges,    // vertex (i, j) at x = j W/(cols-1), y = i H/(rows-1) (dvs::core's warp mesh)
};

// An inverse warp mesh as plain vertex arrays: for each vertex of a cols x rows grid laid evenly
// over the output (virtual) frame, the input-frame pixel it samples. x and y are row-major, size
// cols * rows.
struct WarpGrid {
  int cols = 0;
  int rows = 0;
  cv::Size frame;  // the output frame the vertices span
  GridSpan span = GridSpan::kPixelCentres;
  std::vector<float> x;
  std::vector<float> y;

  // Throws std::invalid_argument unless the grid is at least 2x2 and the arrays match.
  void validate() const;
};

// The grid of a single homography mapping output pixels to input pixels.
WarpGrid homography_grid(const cv::Matx33d& output_to_input, int cols, int rows, cv::Size frame,
                         GridSpan span = GridSpan::kPixelCentres);
// The identity grid (each output pixel samples the same input pixel).
WarpGrid identity_grid(int cols, int rows, cv::Size frame, GridSpan span = GridSpan::kPixelCentres);
// Output-pixel position of vertex column j / row i of a grid.
double grid_vertex_x(const WarpGrid& grid, int j);
double grid_vertex_y(const WarpGrid& grid, int i);

// Whether MeshRenderer::warp_rows has a vector sampler at `level` (AVX2, AVX-512); elsewhere it
// samples one pixel at a time, slower than cv::remap.
bool plane_warp_is_vectorized(simd::Level level);

struct RenderOptions {
  // Crop: the output shows the central 1/zoom of the virtual frame, scaled to the full output size
  // (zoom >= 1 hides the borders a warp uncovers; 1 = no crop).
  double zoom = 1.0;
  int border_mode = cv::BORDER_CONSTANT;
  cv::Scalar border_value = cv::Scalar(0, 0, 0);
  int interpolation = cv::INTER_LINEAR;
  // Convert the float map to OpenCV's fixed-point (CV_16SC2 + CV_16UC1) form before remapping.
  // It only pays when one map serves many frames: with a new mesh per frame the conversion pass
  // costs more than remap saves (bench_video_render at 1080p: 6.7 ms float vs 13.7 ms converted,
  // main-thread CPU time on a loaded 2-core machine).
  bool fixed_point_map = false;
};

// Renders frames through an inverse warp mesh: bilinear interpolation of the coarse grid into a
// dense output->input map, then cv::remap. Buffers and the per-column interpolation weights are
// kept between frames, so a stream of frames of one size allocates nothing after the first.
class MeshRenderer {
 public:
  MeshRenderer(cv::Size output_size, RenderOptions options = {});

  // Builds the dense map for a grid spanning a frame of the output size.
  void build_map(const WarpGrid& grid);
  // The same map a band at a time, for callers that use each band at once while it is in cache:
  // prepare() checks the grid and sets up the interpolation weights, then fill_map_rows() writes
  // rows [y0, y1) of the dense map into `rows` (CV_32FC2, (y1 - y0) x width), exactly the values
  // build_map() gives those rows. fill_map_rows is const: bands may be filled concurrently.
  void prepare(const WarpGrid& grid);
  void fill_map_rows(const WarpGrid& grid, int y0, int y1, cv::Mat& rows) const;
  // Rows [y0, y1) of `output`, sampled from `input` through `grid` by dvs's own bilinear kernel
  // at `level` (stabilizer/video/src/render/warp.kernel.cpp), with no dense map: each row's source
  // coordinates are made in cache and used at once. prepare() the grid first. Both planes have
  // one channel of 8 or 16 bits and the same type; `output` has the output size. Needs
  // INTER_LINEAR and BORDER_CONSTANT (border_value[0]). Positions are quantized to 1/128 pixel
  // (cv::remap's: 1/32). const: bands may be warped concurrently.
  void warp_rows(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output, int y0, int y1,
                 simd::Level level) const;
  // The same through the kernel's plain per-pixel reference: what every level gives, bit for bit.
  void warp_rows_reference(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output, int y0,
                           int y1) const;

  // Remaps `input` through the map last built into `output` (allocated to the output size).
  void remap(const cv::Mat& input, cv::Mat& output);
  void render(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output) {
    build_map(grid);
    remap(input, output);
  }
  // The dense map last built, CV_32FC2, output size: (x, y) of the input pixel for each output
  // pixel.
  const cv::Mat& dense_map() const { return map_; }
  const RenderOptions& options() const { return options_; }

 private:
  void prepare_weights(const WarpGrid& grid);
  // The grid's vertex row interpolated at output row `yo` (grid.cols values each).
  void grid_row(const WarpGrid& grid, int yo, float* vx, float* vy) const;
  template <class RowWarp>
  void warp_rows_with(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output, int y0, int y1,
                      RowWarp&& row_warp) const;

  cv::Size size_;
  RenderOptions options_;
  cv::Mat map_;
  cv::Mat map_fixed_xy_;
  cv::Mat map_fixed_frac_;
  // For each output column / row: the grid cell it falls in and the weight of the next vertex.
  std::vector<int> col_cell_;
  std::vector<float> col_weight_;
  std::vector<int> col_cell_begin_;  // first output column of each grid cell, then the width
  std::vector<int> row_cell_;
  std::vector<float> row_weight_;
  int weights_cols_ = 0;
  int weights_rows_ = 0;
  GridSpan weights_span_ = GridSpan::kPixelCentres;
};

}  // namespace dvs::video
