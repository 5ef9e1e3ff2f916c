#include "dvs/core/sensors/axis_map.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <set>
#include <stdexcept>

namespace dvs::core {
namespace {

TEST(AxisMap, LettersNameTheInputAxisOfEachOutputAxis) {
  EXPECT_TRUE(signed_permutation_from_letters("XYZ").isIdentity());
  const Eigen::Matrix3d m = signed_permutation_from_letters("YxZ");
  const Eigen::Vector3d v = m * Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(v, Eigen::Vector3d(2, -1, 3));
  EXPECT_EQ(letters_from_signed_permutation(m), "YxZ");
}

// Gyroflow's frame is x = image up, y = image left, z = backward; ours x right, y down, z forward.
// The unit vectors, written out by hand rather than through the matrix under test.
TEST(AxisMap, GyroflowFrameInOurs) {
  const Eigen::Matrix3d g = gyroflow_to_camera();
  EXPECT_EQ(g * Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0));  // up = -y
  EXPECT_EQ(g * Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(-1, 0, 0));  // left = -x
  EXPECT_EQ(g * Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, -1));  // back = -z
  EXPECT_TRUE((g * g).isIdentity());
  // Both frames are right-handed, so the map between them is a proper rotation.
  EXPECT_NEAR(g.determinant(), 1.0, 1e-15);
}

TEST(AxisMap, GyroflowOrientationStrings) {
  // Physical camera-frame columns are labelled yxz: the map is the identity.
  EXPECT_TRUE(camera_map_from_orientation(kCameraFrameOrientation).isIdentity());
  // XYZ: the columns are Gyroflow's own axes.
  EXPECT_EQ(camera_map_from_orientation("XYZ"), gyroflow_to_camera());
  // Gyroflow's default for a file without the line: columns (a, b, c) feed g = (-a, -c, b).
  const Eigen::Vector3d cam =
      camera_map_from_orientation(kGyroflowDefaultOrientation) * Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(cam, Eigen::Vector3d(3, 1, -2));  // (-g_y, -g_x, -g_z)
  for (const auto& m : all_axis_maps()) {
    const std::string o = orientation_from_camera_map(m);
    EXPECT_EQ(camera_map_from_orientation(o), m) << o;
  }
}

TEST(AxisMap, RefusesBadStrings) {
  for (const char* bad : {"", "XY", "XYZW", "XXZ", "XyY", "ABC", "X1Z"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(signed_permutation_from_letters(bad), std::invalid_argument);
    EXPECT_THROW(camera_map_from_orientation(bad), std::invalid_argument);
  }
  EXPECT_THROW(letters_from_signed_permutation(Eigen::Matrix3d::Constant(0.5)),
               std::invalid_argument);
  EXPECT_THROW(orientation_from_camera_map(Eigen::Matrix3d::Constant(0.5)), std::invalid_argument);
}

TEST(AxisMap, TwentyFourProperAndTwentyFourImproper) {
  const auto all = all_axis_maps();
  std::set<std::string> names;
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_TRUE(is_signed_permutation(all[i]));
    EXPECT_NEAR(all[i].determinant(), i < 24 ? 1.0 : -1.0, 1e-12);
    const std::string o = letters_from_signed_permutation(all[i]);
    names.insert(o);
    EXPECT_EQ(signed_permutation_from_letters(o), all[i]);
  }
  EXPECT_EQ(names.size(), 48u);
  EXPECT_TRUE(proper_axis_maps()[0].isIdentity());
}

}  // namespace
}  // namespace dvs::core
