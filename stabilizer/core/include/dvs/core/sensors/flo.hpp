#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace dvs::core {

// A Middlebury .flo optical flow: float32 tag 202021.25, int32 width, int32 height, then
// width*height (u, v) float32 pairs, row-major, little-endian.
struct FlowField {
  int width = 0;
  int height = 0;
  std::vector<float> uv;  // 2 * width * height
  float u(int x, int y) const { return uv[2 * (static_cast<std::size_t>(y) * width + x)]; }
  float v(int x, int y) const { return uv[2 * (static_cast<std::size_t>(y) * width + x) + 1]; }
};

inline constexpr int kMaxFloSide = 16384;

// Throws SensorFormatError (line 0) on a wrong tag, a size outside 1..kMaxFloSide, a file whose
// length does not match, or a non-finite value other than the Middlebury "unknown" (|v| > 1e9,
// which is kept as is).
FlowField parse_flo(std::string_view bytes, const std::string& name);
FlowField read_flo(const std::string& path);
std::string format_flo(const FlowField& flow);
void write_flo(const std::string& path, const FlowField& flow);

}  // namespace dvs::core
