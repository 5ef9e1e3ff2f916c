#include "dvs/core/smoothing/pose_path.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace dvs::core::smoothing {
namespace {

std::string temp_file(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("dvs_pose_path_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(RotationLogExp, RoundTrip) {
  const Eigen::Vector3d v(0.3, -0.2, 0.9);
  EXPECT_LT((rotation_log(rotation_exp(v)) - v).norm(), 1e-12);
  EXPECT_LT(rotation_log(Quat::identity()).norm(), 1e-15);
}

TEST(PosePath, InterpolatesAlongTheArcAndClamps) {
  PosePath p;
  p.push_back(0, Quat::identity());
  p.push_back(100, rotation_exp({0.0, 0.4, 0.0}));
  EXPECT_NEAR(rotation_log(p.at(25)).y(), 0.1, 1e-12);
  EXPECT_NEAR(rotation_log(p.at(-5)).y(), 0.0, 1e-12);
  EXPECT_NEAR(rotation_log(p.at(500)).y(), 0.4, 1e-12);
  EXPECT_THROW(p.push_back(100, Quat::identity()), std::invalid_argument);
  EXPECT_THROW(PosePath{}.at(0), std::logic_error);
}

TEST(PoseCsv, RoundTripKeepsNanosecondsAndRotation) {
  PosePath p;
  p.push_back(1'234'567'891'234, rotation_exp({0.01, 0.02, -0.03}));
  p.push_back(1'234'600'000'001, rotation_exp({0.5, 0.0, 0.1}));
  const std::string f = temp_file("round_trip.csv");
  write_pose_csv(f, p);
  const PosePath r = read_pose_csv(f);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.t_ns[0], p.t_ns[0]);
  EXPECT_EQ(r.t_ns[1], p.t_ns[1]);
  EXPECT_LT(angle_between(r.q[1], p.q[1]), 1e-10);
  std::filesystem::remove(f);
}

TEST(PoseCsv, MalformedInputNamesFileAndLine) {
  const std::string f = temp_file("bad.csv");
  {
    std::ofstream out(f);
    out << "t_ns,qx,qy,qz,qw\n0,0,0,0,1\n10,0,0,x,1\n";
  }
  try {
    read_pose_csv(f);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(f + ":3"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(f);
    out << "t_ns,qx,qy,qz,qw\n10,0,0,0,1\n5,0,0,0,1\n";
  }
  EXPECT_THROW(read_pose_csv(f), std::runtime_error);
  {
    std::ofstream out(f);
    out << "t_ns,qx,qy,qz,qw\n10,0,0,0,2\n";
  }
  EXPECT_THROW(read_pose_csv(f), std::runtime_error);
  std::filesystem::remove(f);
  EXPECT_THROW(read_pose_csv(f), std::runtime_error);
}

}  // namespace
}  // namespace dvs::core::smoothing
