#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "dvs/core/smoothing/pose_path.hpp"

namespace dvs::core::smoothing {

// dvs_run's --path-csv: one row per stabilized frame, world->camera quaternions (x, y, z, w) at
// the frame's centre time, w >= 0:
//   frame,t_ns,real_qx,real_qy,real_qz,real_qw,virtual_qx,virtual_qy,virtual_qz,virtual_qw
// `frame` is the index of the frame in the input video (frames skipped by --allow-partial keep
// their numbers), so a path lines up with the video without counting rows.
struct CameraPathCsv {
  std::vector<long> frames;
  PosePath real;
  PosePath virtual_path;
};

std::string format_camera_path_csv(const PosePath& real, const PosePath& virtual_path,
                                   long first_frame);
// Throws SensorFormatError naming the file and line (header, column count, numbers, a
// quaternion that is not unit length, frames or times that do not increase).
CameraPathCsv parse_camera_path_csv(std::string_view text, const std::string& name);
CameraPathCsv read_camera_path_csv(const std::string& path);

// Either layout, as a user hands it to dvs_eval: a pose CSV (t_ns,qx,qy,qz,qw) as is, or a
// camera path CSV's virtual poses (or its real ones with `real`).
PosePath read_path_any(const std::string& path, bool real = false);

}  // namespace dvs::core::smoothing
