#include "dvs/core/smoothing/camera_path_csv.hpp"

#include <gtest/gtest.h>

#include "dvs/core/sensors/sensor_error.hpp"

namespace dvs::core::smoothing {
namespace {

TEST(CameraPathCsv, RoundTripKeepsFrameNumbersAndBothPaths) {
  PosePath real, virt;
  for (int k = 0; k < 5; ++k) {
    real.push_back(1'000 + 33'333'333LL * k, rotation_exp({0.01 * k, -0.02 * k, 0.003}));
    virt.push_back(1'000 + 33'333'333LL * k, rotation_exp({0.005 * k, 0.0, 0.001}));
  }
  const std::string text = format_camera_path_csv(real, virt, 7);
  const CameraPathCsv back = parse_camera_path_csv(text, "p.csv");
  ASSERT_EQ(back.frames.size(), 5u);
  EXPECT_EQ(back.frames.front(), 7);
  EXPECT_EQ(back.frames.back(), 11);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(back.real.t_ns[k], real.t_ns[k]);
    EXPECT_LT(angle_between(back.real.q[k], real.q[k]), 1e-15);
    EXPECT_LT(angle_between(back.virtual_path.q[k], virt.q[k]), 1e-15);
  }
}

TEST(CameraPathCsv, BadFilesNameTheLine) {
  const std::string header =
      "frame,t_ns,real_qx,real_qy,real_qz,real_qw,virtual_qx,virtual_qy,virtual_qz,virtual_qw\n";
  const auto line_of = [](const std::string& text) {
    try {
      parse_camera_path_csv(text, "p.csv");
    } catch (const SensorFormatError& e) {
      return static_cast<long>(e.line());
    }
    return -1L;
  };
  EXPECT_EQ(line_of("t_ns,qx,qy,qz,qw\n"), 1);
  EXPECT_EQ(line_of(header + "0,5,0,0,0,1,0,0,0\n"), 2);                         // 9 columns
  EXPECT_EQ(line_of(header + "0,5,0,0,0,2,0,0,0,1\n"), 2);                       // not unit
  EXPECT_EQ(line_of(header + "1,5,0,0,0,1,0,0,0,1\n1,6,0,0,0,1,0,0,0,1\n"), 3);  // frame repeats
  EXPECT_EQ(line_of(header), 0);                                                 // no frame
  EXPECT_EQ(line_of(""), 0);
}

}  // namespace
}  // namespace dvs::core::smoothing
