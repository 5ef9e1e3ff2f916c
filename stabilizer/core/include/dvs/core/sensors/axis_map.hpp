#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>

namespace dvs::core {

// An axis map M takes a device-axis vector v (as the file stores it) into the image frame
// (x right, y down, z forward): v_image = M * v_device.
//
// Orientation strings follow Gyroflow's rule: character i names the device axis that becomes
// image axis i, uppercase as is, lowercase negated. "XYZ" is the identity; "YxZ" gives
// image x = device y, image y = -device x, image z = device z.
// Throws std::invalid_argument unless the string is three letters naming x, y, z once each.
Eigen::Matrix3d axis_map_from_orientation(std::string_view orientation);
// The inverse; throws std::invalid_argument unless M is a signed permutation matrix.
std::string orientation_from_axis_map(const Eigen::Matrix3d& map);
// True for a matrix whose rows and columns each hold exactly one +-1.
bool is_signed_permutation(const Eigen::Matrix3d& map);

// The 24 signed permutation matrices with determinant +1 (the proper rotations of the axes),
// identity first.
std::array<Eigen::Matrix3d, 24> proper_axis_maps();
// All 48 signed permutations (proper first, then the 24 improper ones).
std::array<Eigen::Matrix3d, 48> all_axis_maps();

}  // namespace dvs::core
