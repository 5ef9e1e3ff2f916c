#include "dvs/core/sensors/axis_map.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <set>
#include <stdexcept>

namespace dvs::core {
namespace {

TEST(AxisMap, OrientationStringsFollowGyroflow) {
  EXPECT_TRUE(axis_map_from_orientation("XYZ").isIdentity());
  const Eigen::Matrix3d m = axis_map_from_orientation("YxZ");
  const Eigen::Vector3d v = m * Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(v, Eigen::Vector3d(2, -1, 3));
  EXPECT_EQ(orientation_from_axis_map(m), "YxZ");
}

TEST(AxisMap, RefusesBadStrings) {
  for (const char* bad : {"", "XY", "XYZW", "XXZ", "XyY", "ABC", "X1Z"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(axis_map_from_orientation(bad), std::invalid_argument);
  }
  EXPECT_THROW(orientation_from_axis_map(Eigen::Matrix3d::Constant(0.5)), std::invalid_argument);
}

TEST(AxisMap, TwentyFourProperAndTwentyFourImproper) {
  const auto all = all_axis_maps();
  std::set<std::string> names;
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_TRUE(is_signed_permutation(all[i]));
    EXPECT_NEAR(all[i].determinant(), i < 24 ? 1.0 : -1.0, 1e-12);
    const std::string o = orientation_from_axis_map(all[i]);
    names.insert(o);
    EXPECT_EQ(axis_map_from_orientation(o), all[i]);
  }
  EXPECT_EQ(names.size(), 48u);
  EXPECT_TRUE(proper_axis_maps()[0].isIdentity());
}

}  // namespace
}  // namespace dvs::core
