#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>

namespace dvs::core {

// An axis map M takes a vector as a file stores it (device axes) into the camera frame (x right,
// y down, z forward): v_camera = M * v_device. Gyro rates mapped by it are physical,
// right-handed body rates (gyro_integration.hpp), so a correct M is a proper rotation.
//
// Letter strings: character i names the input axis that becomes output axis i, uppercase as is,
// lowercase negated ("YxZ": out = (in_y, -in_x, in_z)). Two frames use them:
//
// - signed_permutation_from_letters: the plain rule, output = our camera frame. Internal only.
// - Gyroflow orientation strings (`.gcsv` `orientation`, --orientation, calibration files): the
//   output is Gyroflow's frame, x = image up, y = image left, z = backward (telemetry-parser
//   tags_impl.rs, gyroflow frame_transform.rs). Our frame is then (-g_y, -g_x, -g_z), so
//   M = G * P(letters) with G = [[0,-1,0],[-1,0,0],[0,0,-1]]. Physical camera-frame rates are
//   "yxz"; a landscape phone's device axes (x up, y left, z out of the screen) are "XYZ";
//   Gyroflow's default for a missing line is "xzY".
//
// Both throw std::invalid_argument unless the string is three letters naming x, y, z once each.
Eigen::Matrix3d signed_permutation_from_letters(std::string_view letters);
// The inverse; throws std::invalid_argument unless M is a signed permutation matrix.
std::string letters_from_signed_permutation(const Eigen::Matrix3d& map);

Eigen::Matrix3d camera_map_from_orientation(std::string_view gyroflow_orientation);
std::string orientation_from_camera_map(const Eigen::Matrix3d& map);
// Gyroflow's frame in ours: v_camera = gyroflow_to_camera() * v_gyroflow (the matrix is its own
// inverse).
Eigen::Matrix3d gyroflow_to_camera();
// What Gyroflow assumes when a .gcsv has no orientation line.
inline constexpr std::string_view kGyroflowDefaultOrientation = "xzY";
// How dvs labels files that already hold physical camera-frame rates.
inline constexpr std::string_view kCameraFrameOrientation = "yxz";

// True for a matrix whose rows and columns each hold exactly one +-1.
bool is_signed_permutation(const Eigen::Matrix3d& map);

// The 24 signed permutation matrices with determinant +1 (the proper rotations of the axes),
// identity first.
std::array<Eigen::Matrix3d, 24> proper_axis_maps();
// All 48 signed permutations (proper first, then the 24 improper ones).
std::array<Eigen::Matrix3d, 48> all_axis_maps();

}  // namespace dvs::core
