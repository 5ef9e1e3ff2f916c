#pragma once

#include <opencv2/core.hpp>

#include "dvs/video/i420_planes.hpp"
#include "dvs/video/mesh_render.hpp"

// Warps a 4:2:0 frame (VideoReader's kI420 layout, 8 or 16 bits per sample) through an inverse
// mesh on its own planes, with no conversion to BGR: the luma plane at full resolution, the two
// chroma planes at half resolution through the same mesh with its vertices halved. This is what
// dvs_run hands the encoder.
namespace dvs::video {

class I420Renderer {
 public:
  // `frame`: the luma size (even). `luma` / `chroma`: the options of each plane's renderer (the
  // border value differs: black luma, neutral chroma); both bilinear with a constant border.
  // `level`: the SIMD level of the warp kernel (one this CPU runs).
  I420Renderer(cv::Size frame, const RenderOptions& luma, const RenderOptions& chroma,
               simd::Level level = simd::best_level());

  // `grid` spans the luma frame. `output` is (re)allocated like `input`. Band by band over
  // OpenCV's threads. Where the level has a vector plane warp (plane_warp_is_vectorized), through
  // MeshRenderer::warp_rows, no dense map: the bits of warp_rows_reference on each plane at every
  // such level and thread count. Elsewhere (SSE2, NEON: OpenCV's remap is faster there than the
  // per-pixel warp) each band's dense map then cv::remap: the bits of render_reference.
  void render(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output);
  // The same from plane views (a decoder's frame where it lies); `output` is a continuous kI420
  // Mat of the planes' depth.
  void render(const WarpGrid& grid, const I420Planes& input, cv::Mat& output);

  // cv::remap's render, for comparison: whole-frame dense maps (MeshRenderer::build_map), then
  // cv::remap per plane (positions quantized to 1/32 pixel instead of 1/128).
  void render_reference(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output);

  // Rows of luma per band (even, so that a band's chroma rows are whole).
  static constexpr int kBandRows = 16;

 private:
  void chroma_grid(const WarpGrid& grid);

  cv::Size size_;
  MeshRenderer luma_;
  MeshRenderer chroma_;
  WarpGrid chroma_grid_;
  simd::Level level_;
};

}  // namespace dvs::video
