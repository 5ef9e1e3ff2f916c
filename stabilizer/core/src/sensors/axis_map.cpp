#include "dvs/core/sensors/axis_map.hpp"

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

namespace dvs::core {

Eigen::Matrix3d signed_permutation_from_letters(std::string_view orientation) {
  const auto bad = [&]() {
    throw std::invalid_argument("orientation '" + std::string(orientation) +
                                "': expected three letters naming x, y and z once each "
                                "(uppercase positive, lowercase negated), e.g. YxZ");
  };
  if (orientation.size() != 3) {
    bad();
  }
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  bool used[3] = {false, false, false};
  for (int row = 0; row < 3; ++row) {
    const char c = orientation[static_cast<std::size_t>(row)];
    int axis = -1;
    double sign = 1.0;
    if (c >= 'X' && c <= 'Z') {
      axis = c - 'X';
    } else if (c >= 'x' && c <= 'z') {
      axis = c - 'x';
      sign = -1.0;
    }
    if (axis < 0 || used[axis]) {
      bad();
    }
    used[axis] = true;
    m(row, axis) = sign;
  }
  return m;
}

bool is_signed_permutation(const Eigen::Matrix3d& m) {
  for (int r = 0; r < 3; ++r) {
    int nonzero_row = 0;
    int nonzero_col = 0;
    for (int c = 0; c < 3; ++c) {
      for (const double v : {m(r, c), m(c, r)}) {
        if (v != 0.0 && v != 1.0 && v != -1.0) {
          return false;
        }
      }
      nonzero_row += m(r, c) != 0.0;
      nonzero_col += m(c, r) != 0.0;
    }
    if (nonzero_row != 1 || nonzero_col != 1) {
      return false;
    }
  }
  return true;
}

std::string letters_from_signed_permutation(const Eigen::Matrix3d& m) {
  if (!is_signed_permutation(m)) {
    throw std::invalid_argument("axis map is not a signed permutation; no orientation string");
  }
  std::string out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (m(r, c) != 0.0) {
        out += static_cast<char>((m(r, c) > 0 ? 'X' : 'x') + c);
      }
    }
  }
  return out;
}

Eigen::Matrix3d gyroflow_to_camera() {
  return (Eigen::Matrix3d() << 0, -1, 0, -1, 0, 0, 0, 0, -1).finished();
}

Eigen::Matrix3d camera_map_from_orientation(std::string_view gyroflow_orientation) {
  return gyroflow_to_camera() * signed_permutation_from_letters(gyroflow_orientation);
}

std::string orientation_from_camera_map(const Eigen::Matrix3d& map) {
  // gyroflow_to_camera() is its own inverse.
  return letters_from_signed_permutation(gyroflow_to_camera() * map);
}

std::array<Eigen::Matrix3d, 48> all_axis_maps() {
  std::array<Eigen::Matrix3d, 48> proper{};
  std::array<Eigen::Matrix3d, 48> improper{};
  int np = 0;
  int ni = 0;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) {
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) {
        m(r, p[r]) = (signs >> r) & 1 ? -1.0 : 1.0;
      }
      if (m.determinant() > 0) {
        proper[static_cast<std::size_t>(np++)] = m;
      } else {
        improper[static_cast<std::size_t>(ni++)] = m;
      }
    }
  }
  std::array<Eigen::Matrix3d, 48> out{};
  for (int i = 0; i < 24; ++i) {
    out[static_cast<std::size_t>(i)] = proper[static_cast<std::size_t>(i)];
    out[static_cast<std::size_t>(24 + i)] = improper[static_cast<std::size_t>(i)];
  }
  return out;
}

std::array<Eigen::Matrix3d, 24> proper_axis_maps() {
  const auto all = all_axis_maps();
  std::array<Eigen::Matrix3d, 24> out{};
  for (std::size_t i = 0; i < 24; ++i) {
    out[i] = all[i];
  }
  return out;
}

}  // namespace dvs::core
