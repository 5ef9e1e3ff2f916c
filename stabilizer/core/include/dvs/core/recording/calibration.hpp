#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

// What a time sync learns about one camera + sensor setup, in a small text file next to the data
// (written by dvs_sync, read by every tool through open_recording). Every field is optional; what
// is absent falls back to the log's own value.
//
//   dvs-calibration,1
//   # comments
//   source,<free text: who wrote it, on what>
//   axis_map,m00,m01,m02,m10,m11,m12,m20,m21,m22   camera = M · file axes (a proper rotation)
//   orientation,XYZ                                 the same as a Gyroflow orientation string
//   time_offset_ns,3140000                          added to every sensor time
//   readout_ns,29829000                             rolling-shutter readout, top row to bottom
//   readout_direction,0                             0 top→bottom, 1 bottom→top
//   intrinsics,fx,fy,cx,cy,width,height
//   frame_index_offset,-1                           image-sequence file N is frame row N + this
//   residual_px,1.57                                the fit's median residual, for the record
//
// Each key at most once; `axis_map` and `orientation` exclude each other.
struct Calibration {
  std::string source;
  std::optional<Eigen::Matrix3d> axis_map;
  std::optional<TimeNs> time_offset_ns;
  std::optional<TimeNs> readout_ns;
  std::optional<int> readout_direction;
  std::optional<Intrinsics> intrinsics;
  std::optional<long> frame_index_offset;
  std::optional<double> residual_px;
};

// Throws SensorFormatError naming the file and line (bad magic, unknown key, a repeated key,
// a field that is not what the key needs, an axis map that is not a rotation).
Calibration read_calibration(const std::string& path);
Calibration parse_calibration_text(std::string_view text, const std::string& name);
std::string format_calibration(const Calibration& c);
// Written through dvs/core/io/output_file.hpp (temporary name, renamed when complete; an
// existing file only replaced as `policy` allows); throws OutputError naming the cause.
void write_calibration(const std::string& path, const Calibration& c, Overwrite policy);

}  // namespace dvs::core
