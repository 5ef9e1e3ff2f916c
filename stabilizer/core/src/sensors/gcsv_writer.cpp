#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sensors/gcsv.hpp"

namespace dvs::core {
namespace {

// 17 significant digits: a double survives the text round trip exactly.
std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string format_gcsv(const SensorLog& log, const GcsvWriteOptions& options, TimeNs time_zero_ns,
                        const std::vector<Eigen::Vector3d>& accel) {
  if (!accel.empty() && accel.size() != log.gyro.size()) {
    throw std::invalid_argument("format_gcsv: accel must have one vector per gyro sample");
  }
  // The file stores device axes: device = M^-1 camera, and M^-1 = M^T for a signed permutation.
  const Eigen::Matrix3d to_device = camera_map_from_orientation(options.orientation).transpose();
  std::string out = "GYROFLOW IMU LOG\nversion,1.3\nid," + options.id + "\norientation," +
                    options.orientation + "\n";
  // Times are integer ns relative to time zero: exact with tscale 1e-9.
  out += "tscale,0.000000001\ngscale,1\nascale,1\n";
  if (options.frame_readout_time_ms) {
    out += "frame_readout_time," + exact(*options.frame_readout_time_ms) + "\n";
  }
  out += "frame_readout_direction," + std::to_string(options.frame_readout_direction) + "\n";
  if (options.lens_profile) {
    if (options.lens_profile->empty() ||
        options.lens_profile->find_first_of(",\"\r\n") != std::string::npos) {
      throw std::invalid_argument(
          "format_gcsv: a lens profile name without comma, quote or line "
          "break is expected, got '" +
          *options.lens_profile + "'");
    }
    out += "lensprofile," + *options.lens_profile + "\n";
  }
  out += accel.empty() ? "t,gx,gy,gz\n" : "t,gx,gy,gz,ax,ay,az\n";
  for (std::size_t i = 0; i < log.gyro.size(); ++i) {
    const Eigen::Vector3d g = to_device * log.gyro[i].omega;
    out += std::to_string(log.gyro[i].t_ns - time_zero_ns);
    for (int k = 0; k < 3; ++k) {
      out += ',';
      out += exact(g[k]);
    }
    if (!accel.empty()) {
      const Eigen::Vector3d a = to_device * accel[i];
      for (int k = 0; k < 3; ++k) {
        out += ',';
        out += exact(a[k]);
      }
    }
    out += "\n";
  }
  return out;
}

void write_gcsv(const std::string& path, const SensorLog& log, const GcsvWriteOptions& options,
                TimeNs time_zero_ns, const std::vector<Eigen::Vector3d>& accel, Overwrite policy) {
  write_file_safely(path, format_gcsv(log, options, time_zero_ns, accel), policy);
}

}  // namespace dvs::core
