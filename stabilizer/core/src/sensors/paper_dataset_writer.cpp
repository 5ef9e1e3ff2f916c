#include <Eigen/LU>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "dvs/core/sensors/paper_dataset.hpp"

namespace dvs::core {
namespace {

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// ns as microseconds with three decimals: exact.
std::string ns_as_us(TimeNs t) {
  const bool neg = t < 0;
  const unsigned long long a =
      neg ? 0ULL - static_cast<unsigned long long>(t) : static_cast<unsigned long long>(t);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s%llu.%03llu", neg ? "-" : "", a / 1000, a % 1000);
  return buf;
}

void write_text(const std::string& path, const std::string& text, Overwrite policy) {
  write_file_safely(path, text, policy);
}

}  // namespace

void write_paper_dataset(const std::string& folder, const SensorLog& log,
                         const PaperWriteOptions& options) {
  if (std::abs(options.axis_map.determinant()) < 1e-9) {
    throw std::invalid_argument("write_paper_dataset: axis map is singular");
  }
  std::filesystem::create_directories(folder);
  // Frame ids count from 0; a frame time is its start plus half the exposure.
  std::string frames;
  for (std::size_t i = 0; i < log.frames.size(); ++i) {
    const FrameTiming& f = log.frames[i];
    const TimeNs t = f.t_start_ns + f.exposure_ns / 2;
    frames += std::to_string(t) + "," + std::to_string(f.exposure_ns) + ",0," +
              std::to_string(f.readout_ns) + "," + std::to_string(t - options.ois_clock_offset_ns) +
              ",1," + std::to_string(i) + "\n";
  }
  write_text(folder + "/" + options.prefix + "frame.txt", frames, options.overwrite);

  const Eigen::Matrix3d to_device = options.axis_map.inverse();
  // The frame id of a sample: the last frame started at or before it.
  const auto frame_of = [&](TimeNs t) {
    std::size_t lo = 0;
    while (lo + 1 < log.frames.size() && log.frames[lo + 1].t_start_ns <= t) {
      ++lo;
    }
    return lo;
  };
  std::string gyro;
  std::size_t frame = 0;
  for (const GyroSample& s : log.gyro) {
    while (frame + 1 < log.frames.size() && log.frames[frame + 1].t_start_ns <= s.t_ns) {
      ++frame;
    }
    const Eigen::Vector3d d = to_device * s.omega;
    gyro += ns_as_us(s.t_ns) + "," + exact(d.x()) + "," + exact(d.y()) + "," + exact(d.z()) + "," +
            std::to_string(s.t_ns) + "," + std::to_string(frame) + "\n";
  }
  write_text(folder + "/" + options.prefix + "gyro.txt", gyro, options.overwrite);

  if (!log.ois.empty()) {
    const double scale = options.active_array_width / options.frame_width;
    std::string ois;
    for (const OisSample& s : log.ois) {
      ois += std::to_string(frame_of(s.t_ns)) + "," + exact(s.ox * scale) + "," +
             exact(s.oy * scale) + "," + std::to_string(s.t_ns - options.ois_clock_offset_ns) +
             "\n";
    }
    write_text(folder + "/" + options.prefix + "ois.txt", ois, options.overwrite);
  }
}

}  // namespace dvs::core
