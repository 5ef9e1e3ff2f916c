#include "dvs/core/sensors/flo.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "dvs/core/sensors/sensor_error.hpp"

namespace dvs::core {
namespace {

constexpr float kTag = 202021.25f;
static_assert(std::endian::native == std::endian::little, ".flo files are little-endian");

template <typename T>
T load(std::string_view bytes, std::size_t offset) {
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof v);
  return v;
}

}  // namespace

FlowField parse_flo(std::string_view bytes, const std::string& name) {
  if (bytes.size() < 12) {
    throw SensorFormatError(name, 0, "a .flo header of 12 bytes",
                            std::to_string(bytes.size()) + " bytes");
  }
  if (load<float>(bytes, 0) != kTag) {
    throw SensorFormatError(name, 0, "the .flo tag 202021.25 (bytes 'PIEH')", "another tag");
  }
  const auto w = load<std::int32_t>(bytes, 4);
  const auto h = load<std::int32_t>(bytes, 8);
  if (w < 1 || h < 1 || w > kMaxFloSide || h > kMaxFloSide) {
    throw SensorFormatError(name, 0, "width and height within 1.." + std::to_string(kMaxFloSide),
                            std::to_string(w) + "x" + std::to_string(h));
  }
  const std::size_t n = 2 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (bytes.size() != 12 + 4 * n) {
    throw SensorFormatError(
        name, 0,
        std::to_string(12 + 4 * n) + " bytes for " + std::to_string(w) + "x" + std::to_string(h),
        std::to_string(bytes.size()) + " bytes");
  }
  FlowField f;
  f.width = w;
  f.height = h;
  f.uv.resize(n);
  std::memcpy(f.uv.data(), bytes.data() + 12, 4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(f.uv[i])) {
      throw SensorFormatError(name, 0, "finite flow values (or |v| > 1e9 for unknown)",
                              "NaN at value " + std::to_string(i));
    }
  }
  return f;
}

FlowField read_flo(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) {
    throw SensorFormatError(path, 0, "a readable .flo file", ec.message());
  }
  if (size > 12 + 8ULL * kMaxFloSide * kMaxFloSide) {
    throw SensorFormatError(path, 0, "a .flo of at most kMaxFloSide^2 pixels",
                            std::to_string(size) + " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (!in) {
    throw SensorFormatError(path, 0, "a readable .flo file", "a short read");
  }
  return parse_flo(bytes, path);
}

std::string format_flo(const FlowField& flow) {
  const std::size_t n =
      2 * static_cast<std::size_t>(flow.width) * static_cast<std::size_t>(flow.height);
  if (flow.width < 1 || flow.height < 1 || flow.uv.size() != n) {
    throw std::invalid_argument("format_flo: uv must hold 2*width*height values");
  }
  std::string out(12 + 4 * n, '\0');
  const std::int32_t w = flow.width;
  const std::int32_t h = flow.height;
  std::memcpy(out.data(), &kTag, 4);
  std::memcpy(out.data() + 4, &w, 4);
  std::memcpy(out.data() + 8, &h, 4);
  std::memcpy(out.data() + 12, flow.uv.data(), 4 * n);
  return out;
}

void write_flo(const std::string& path, const FlowField& flow) {
  const std::string bytes = format_flo(flow);
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    throw std::runtime_error("write_flo: cannot write " + path);
  }
}

}  // namespace dvs::core
