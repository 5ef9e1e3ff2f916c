#include "dvs/core/smoothing/camera_path_csv.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "dvs/core/sensors/sensor_log_builder.hpp"
#include "dvs/core/sensors/text_fields.hpp"

namespace dvs::core::smoothing {
namespace {

constexpr std::string_view kHeader =
    "frame,t_ns,real_qx,real_qy,real_qz,real_qw,virtual_qx,virtual_qy,virtual_qz,virtual_qw";

Quat unit(const std::vector<std::string_view>& f, std::size_t at, const LineRef& ref) {
  const Quat q{parse_finite_double(f[at], ref, "qx"), parse_finite_double(f[at + 1], ref, "qy"),
               parse_finite_double(f[at + 2], ref, "qz"),
               parse_finite_double(f[at + 3], ref, "qw")};
  const double n = norm(q);
  if (!(std::abs(n - 1.0) < 1e-3)) {
    throw_format_error(ref, "a unit quaternion", "norm " + std::to_string(n));
  }
  return normalized(q);
}

}  // namespace

std::string format_camera_path_csv(const PosePath& real, const PosePath& virt, long first_frame) {
  if (real.size() != virt.size()) {
    throw std::invalid_argument("format_camera_path_csv: real and virtual paths differ in length");
  }
  std::ostringstream f;
  f << kHeader << '\n' << std::setprecision(17);
  for (std::size_t i = 0; i < real.size(); ++i) {
    const Quat r = canonical(real.q[i]);
    const Quat v = canonical(virt.q[i]);
    f << first_frame + static_cast<long>(i) << ',' << real.t_ns[i] << ',' << r.x << ',' << r.y
      << ',' << r.z << ',' << r.w << ',' << v.x << ',' << v.y << ',' << v.z << ',' << v.w << '\n';
  }
  return f.str();
}

CameraPathCsv parse_camera_path_csv(std::string_view text, const std::string& name) {
  CameraPathCsv out;
  bool header = false;
  for_each_line_in(text, [&](std::string_view raw, std::size_t number) {
    const LineRef at{&name, number};
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') {
      return;
    }
    if (!header) {
      if (line != kHeader) {
        throw_format_error(at, "the header " + std::string(kHeader), quote_field(line));
      }
      header = true;
      return;
    }
    const auto f = split_fields(line, ',');
    if (f.size() != 10) {
      throw_format_error(at, "10 columns", std::to_string(f.size()) + " columns");
    }
    const long frame = static_cast<long>(parse_int64(f[0], at, "frame index"));
    const TimeNs t = parse_int64(f[1], at, "t_ns");
    if (!out.frames.empty() && (frame <= out.frames.back() || t <= out.real.t_ns.back())) {
      throw_format_error(at, "frames and times that increase",
                         std::string(f[0]) + ", " + std::string(f[1]));
    }
    out.frames.push_back(frame);
    out.real.push_back(t, unit(f, 2, at));
    out.virtual_path.push_back(t, unit(f, 6, at));
  });
  if (!header) {
    throw SensorFormatError(name, 0, "the header " + std::string(kHeader), "an empty file");
  }
  if (out.frames.empty()) {
    throw SensorFormatError(name, 0, "at least one frame", "none");
  }
  return out;
}

CameraPathCsv read_camera_path_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error(path + ": cannot open the camera path CSV");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_camera_path_csv(ss.str(), path);
}

PosePath read_path_any(const std::string& path, bool real) {
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  if (first.rfind("frame,t_ns,", 0) == 0) {
    CameraPathCsv c = read_camera_path_csv(path);
    return real ? c.real : c.virtual_path;
  }
  return read_pose_csv(path);
}

}  // namespace dvs::core::smoothing
