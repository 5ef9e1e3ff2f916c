// .gcsv axes checked against Gyroflow's documented behaviour, not against dvs's own writer:
// with `orientation,XYZ` the columns are Gyroflow's axes (x up, y left, z back) and rates are
// right-handed, so a positive first column is a pan left (the scene moves right), a positive
// second column a tilt down (the scene moves up), a positive third column a roll that turns the
// image clockwise.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dvs/core/motion/gyro_integration.hpp"
#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sensors/gcsv.hpp"

namespace dvs::core {
namespace {

constexpr double kFocal = 800.0;

// Image position (relative to the principal point) of world point x after integrating the file.
Eigen::Vector2d after(const std::string& gcsv, const Eigen::Vector3d& x) {
  const auto poses = integrate_gyro(parse_gcsv_text(gcsv, "doc.gcsv").log.gyro);
  const Eigen::Vector3d p = to_rotation_matrix(poses.back().q) * x;
  return {kFocal * p.x() / p.z(), kFocal * p.y() / p.z()};
}

std::string file_with(const std::string& orientation, const std::string& row) {
  return "GYROFLOW IMU LOG\nversion,1.3\norientation," + orientation +
         "\ntscale,0.001\nt,gx,gy,gz\n0," + row + "\n100," + row + "\n";
}

TEST(GcsvGyroflowConvention, FirstColumnPansLeftSceneMovesRight) {
  const Eigen::Vector2d p = after(file_with("XYZ", "1,0,0"), {0, 0, 1});
  EXPECT_GT(p.x(), 50.0);  // 0.1 rad at f = 800: about 80 px
  EXPECT_NEAR(p.y(), 0.0, 1e-9);
}

TEST(GcsvGyroflowConvention, SecondColumnMovesTheCentreUp) {
  const Eigen::Vector2d p = after(file_with("XYZ", "0,1,0"), {0, 0, 1});
  EXPECT_LT(p.y(), -50.0);
  EXPECT_NEAR(p.x(), 0.0, 1e-9);
}

TEST(GcsvGyroflowConvention, ThirdColumnTurnsTheImageClockwise) {
  // Clockwise on screen (y down): a point right of centre moves down, one below it moves left.
  const Eigen::Vector2d right = after(file_with("XYZ", "0,0,1"), {0.3, 0, 1});
  const Eigen::Vector2d below = after(file_with("XYZ", "0,0,1"), {0, 0.3, 1});
  EXPECT_GT(right.y(), 10.0);
  EXPECT_LT(below.x(), -10.0);
}

// A file in the documentation's style (orientation YxZ, raw integer rows scaled by gscale), and
// the same motion under other orientation strings with the columns permuted and negated to
// match, give the same camera path.
TEST(GcsvGyroflowConvention, OrientationStringsAndPermutedColumnsAgree) {
  // Gyroflow-axis rates of a wobbly motion, as integers of 1e-4 rad/s.
  std::vector<Eigen::Vector3d> g;
  for (int i = 0; i < 200; ++i) {
    g.push_back({std::round(3000 * std::sin(0.05 * i)), std::round(-2000 * std::cos(0.031 * i)),
                 std::round(1000 * std::sin(0.11 * i + 1))});
  }
  const auto write = [&](const std::string& orientation) {
    // Letter k of the string says which column feeds Gyroflow axis k (lowercase: negated), so
    // column c holds ±g_k for the letter k naming c.
    std::string text = "GYROFLOW IMU LOG\nversion,1.3\nid,doc_style\norientation," + orientation +
                       "\ntscale,0.001\ngscale,0.0001\nt,gx,gy,gz\n";
    for (std::size_t i = 0; i < g.size(); ++i) {
      double col[3] = {0, 0, 0};
      for (int k = 0; k < 3; ++k) {
        const char letter = orientation[static_cast<std::size_t>(k)];
        const bool negated = letter >= 'a';
        const int c = negated ? letter - 'x' : letter - 'X';
        col[c] = negated ? -g[i][k] : g[i][k];
      }
      text += std::to_string(i * 5) + "," + std::to_string(static_cast<long>(col[0])) + "," +
              std::to_string(static_cast<long>(col[1])) + "," +
              std::to_string(static_cast<long>(col[2])) + "\n";
    }
    return integrate_gyro(parse_gcsv_text(text, orientation + ".gcsv").log.gyro);
  };
  const auto reference = write("YxZ");
  // Proper rotations only: a reflection (xzY: one swap, two negations) is refused like a
  // calibration file's (issue 32), since physical rates never need a mirror.
  EXPECT_THROW(write("xzY"), SensorFormatError);
  for (const char* o : {"XYZ", "XzY", "yxz", "ZyX", "zXy"}) {
    SCOPED_TRACE(o);
    const auto other = write(o);
    ASSERT_EQ(other.size(), reference.size());
    for (std::size_t i = 0; i < other.size(); ++i) {
      ASSERT_LT(angle_between(other[i].q, reference[i].q), 1e-12) << "sample " << i;
    }
  }
  // And it is a real motion, not a standstill that every labelling would agree on.
  EXPECT_GT(angle_between(reference.back().q, Quat::identity()), 0.01);
}

}  // namespace
}  // namespace dvs::core
