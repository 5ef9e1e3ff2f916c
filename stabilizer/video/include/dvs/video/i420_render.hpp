#pragma once

#include <opencv2/core.hpp>

#include "dvs/video/mesh_render.hpp"

// Warps a 4:2:0 frame (VideoReader's kI420 layout, 8 or 16 bits per sample) through an inverse
// mesh on its own planes, with no conversion to BGR: the luma plane at full resolution, the two
// chroma planes at half resolution through the same mesh with its vertices halved. This is what
// dvs_run hands the encoder.
namespace dvs::video {

class I420Renderer {
 public:
  // `frame`: the luma size (even). `luma` / `chroma`: the options of each plane's renderer (the
  // border value differs: black luma, neutral chroma).
  I420Renderer(cv::Size frame, const RenderOptions& luma, const RenderOptions& chroma);

  // `grid` spans the luma frame. `output` is (re)allocated like `input`. Band by band: each band's
  // dense map is built and used while it is in cache (a whole 1080p map is 16 MB), the bands
  // spread over OpenCV's threads. Bit for bit what render_reference() gives.
  void render(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output);

  // The plain form: whole-frame dense maps (MeshRenderer::build_map), then cv::remap per plane.
  void render_reference(const WarpGrid& grid, const cv::Mat& input, cv::Mat& output);

  // Rows of luma per band (even, so that a band's chroma rows are whole).
  static constexpr int kBandRows = 16;

 private:
  void chroma_grid(const WarpGrid& grid);

  cv::Size size_;
  MeshRenderer luma_;
  MeshRenderer chroma_;
  WarpGrid chroma_grid_;
};

}  // namespace dvs::video
