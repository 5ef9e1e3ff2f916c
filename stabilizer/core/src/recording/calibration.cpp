#include "dvs/core/recording/calibration.hpp"

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sensors/plausibility.hpp"
#include "dvs/core/sensors/sensor_log_builder.hpp"
#include "dvs/core/sensors/text_fields.hpp"

namespace dvs::core {
namespace {

constexpr std::string_view kMagic = "dvs-calibration,1";

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

class CalibrationParser {
 public:
  explicit CalibrationParser(std::string name) : name_(std::move(name)) {}

  void feed(std::string_view raw) {
    const LineRef at{&name_, ++line_};
    const std::string_view line = trim(raw);
    if (!seen_magic_) {
      if (line != kMagic) {
        throw_format_error(at, "the first line 'dvs-calibration,1'", quote_field(line));
      }
      seen_magic_ = true;
      return;
    }
    if (line.empty() || line.front() == '#') {
      return;
    }
    const auto f = split_fields(line, ',');
    const std::string key(f[0]);
    if (!keys_.insert(key).second) {
      throw_format_error(at, "each key once", "a second '" + key + "'");
    }
    const auto need = [&](std::size_t n) {
      if (f.size() != n + 1) {
        throw_format_error(at, key + " with " + std::to_string(n) + " value(s)",
                           std::to_string(f.size() - 1) + " value(s)");
      }
    };
    if (key == "source") {
      out_.source = std::string(trim(line.substr(line.find(',') + 1)));
    } else if (key == "axis_map" || key == "orientation") {
      if (out_.axis_map) {
        throw_format_error(at, "axis_map or orientation, not both", quote_field(line));
      }
      Eigen::Matrix3d m;
      if (key == "orientation") {
        need(1);
        try {
          m = camera_map_from_orientation(f[1]);
        } catch (const std::invalid_argument&) {
          throw_format_error(at, "a Gyroflow orientation like XYZ", quote_field(f[1]));
        }
      } else {
        need(9);
        for (int i = 0; i < 9; ++i) {
          m(i / 3, i % 3) = parse_finite_double(f[static_cast<std::size_t>(i + 1)], at, "axis_map");
        }
      }
      if (!is_proper_rotation(m)) {
        throw_format_error(at,
                           "a proper rotation (orthonormal, determinant +1; a reflection means the "
                           "rates have the wrong sign convention)",
                           "determinant " + exact(m.determinant()));
      }
      out_.axis_map = m;
    } else if (key == "time_offset_ns") {
      need(1);
      out_.time_offset_ns = parse_int64(f[1], at, "time_offset_ns");
    } else if (key == "readout_ns") {
      need(1);
      const auto r = parse_int64(f[1], at, "readout_ns");
      if (r < 0 || r > 1'000'000'000) {
        throw_format_error(at, "readout_ns within 0..1e9", std::string(f[1]));
      }
      out_.readout_ns = r;
    } else if (key == "readout_direction") {
      need(1);
      const auto d = parse_int64(f[1], at, "readout_direction");
      if (d != 0 && d != 1) {
        throw_format_error(at, "readout_direction 0 (top to bottom) or 1 (bottom to top)",
                           std::string(f[1]));
      }
      out_.readout_direction = static_cast<int>(d);
    } else if (key == "intrinsics") {
      need(6);
      Intrinsics k;
      k.fx = parse_finite_double(f[1], at, "fx");
      k.fy = parse_finite_double(f[2], at, "fy");
      k.cx = parse_finite_double(f[3], at, "cx");
      k.cy = parse_finite_double(f[4], at, "cy");
      const auto w = parse_int64(f[5], at, "width");
      const auto h = parse_int64(f[6], at, "height");
      if (!(k.fx > 0 && k.fy > 0 && k.fx <= 1e7 && k.fy <= 1e7) || w <= 0 || h <= 0 || w > 65536 ||
          h > 65536) {
        throw_format_error(at, "focal lengths within (0, 1e7] px and a size within 1..65536",
                           quote_field(line));
      }
      k.width = static_cast<int>(w);
      k.height = static_cast<int>(h);
      out_.intrinsics = k;
    } else if (key == "frame_index_offset") {
      need(1);
      const auto o = parse_int64(f[1], at, "frame_index_offset");
      if (o < -1'000'000'000 || o > 1'000'000'000) {
        throw_format_error(at, "frame_index_offset within +-1e9", std::string(f[1]));
      }
      out_.frame_index_offset = static_cast<long>(o);
    } else if (key == "residual_px") {
      need(1);
      out_.residual_px = parse_finite_double(f[1], at, "residual_px");
    } else {
      throw_format_error(at,
                         "a key source, axis_map, orientation, time_offset_ns, readout_ns, "
                         "readout_direction, intrinsics, frame_index_offset or residual_px",
                         quote_field(f[0]));
    }
  }

  Calibration finish() {
    if (!seen_magic_) {
      throw SensorFormatError(name_, 0, "the first line 'dvs-calibration,1'", "an empty file");
    }
    return out_;
  }

 private:
  std::string name_;
  std::size_t line_ = 0;
  bool seen_magic_ = false;
  std::set<std::string> keys_;
  Calibration out_;
};

}  // namespace

Calibration parse_calibration_text(std::string_view text, const std::string& name) {
  CalibrationParser p(name);
  for_each_line_in(text, [&](std::string_view line, std::size_t) { p.feed(line); });
  return p.finish();
}

Calibration read_calibration(const std::string& path) {
  CalibrationParser p(path);
  SensorLimits limits;
  limits.max_file_bytes = 1 << 20;
  for_each_line(path, limits, [&](std::string_view line, std::size_t) { p.feed(line); });
  return p.finish();
}

std::string format_calibration(const Calibration& c) {
  std::string out(kMagic);
  out += '\n';
  if (!c.source.empty()) {
    out += "source," + c.source + "\n";
  }
  if (c.axis_map) {
    bool signed_permutation = is_signed_permutation(*c.axis_map);
    if (signed_permutation) {
      out += "orientation," + orientation_from_camera_map(*c.axis_map) + "\n";
    } else {
      out += "axis_map";
      for (int i = 0; i < 9; ++i) {
        out += "," + exact((*c.axis_map)(i / 3, i % 3));
      }
      out += "\n";
    }
  }
  if (c.time_offset_ns) {
    out += "time_offset_ns," + std::to_string(*c.time_offset_ns) + "\n";
  }
  if (c.readout_ns) {
    out += "readout_ns," + std::to_string(*c.readout_ns) + "\n";
  }
  if (c.readout_direction) {
    out += "readout_direction," + std::to_string(*c.readout_direction) + "\n";
  }
  if (c.intrinsics) {
    const Intrinsics& k = *c.intrinsics;
    out += "intrinsics," + exact(k.fx) + "," + exact(k.fy) + "," + exact(k.cx) + "," + exact(k.cy) +
           "," + std::to_string(k.width) + "," + std::to_string(k.height) + "\n";
  }
  if (c.frame_index_offset) {
    out += "frame_index_offset," + std::to_string(*c.frame_index_offset) + "\n";
  }
  if (c.residual_px) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.4f", *c.residual_px);
    out += std::string("residual_px,") + buf + "\n";
  }
  return out;
}

void write_calibration(const std::string& path, const Calibration& c, Overwrite policy) {
  write_file_safely(path, format_calibration(c), policy);
}

}  // namespace dvs::core
