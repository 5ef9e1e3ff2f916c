#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/quaternion.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core::smoothing {

// Rotation vector (axis * angle, radians) of a unit quaternion, taking the shortest arc.
Eigen::Vector3d rotation_log(const Quat& q);
// Unit quaternion of a rotation vector.
Quat rotation_exp(const Eigen::Vector3d& v);

// A camera orientation path: one world->camera quaternion per time (strictly increasing t_ns).
// Used for virtual paths written by stabilizers and for the true intended path of dvs_synth.
struct PosePath {
  std::vector<TimeNs> t_ns;
  std::vector<Quat> q;

  std::size_t size() const { return t_ns.size(); }
  bool empty() const { return t_ns.empty(); }
  // Orientation at t along the shortest arc between the two samples around it; clamped to the
  // first / last sample outside the path. Throws std::logic_error on an empty path.
  Quat at(TimeNs t) const;
  // Appends a sample; throws std::invalid_argument unless t_ns increases strictly.
  void push_back(TimeNs t, const Quat& orientation);
};

// CSV with a header line `t_ns,qx,qy,qz,qw` and one row per sample. Throws std::runtime_error
// naming the file and line on malformed input (wrong column count, non-numbers, unsorted time).
PosePath read_pose_csv(const std::string& path);
// Written through dvs/core/io/output_file.hpp (temporary name, renamed when complete).
void write_pose_csv(const std::string& path, const PosePath& path_data,
                    Overwrite policy = Overwrite::kYes);

}  // namespace dvs::core::smoothing
