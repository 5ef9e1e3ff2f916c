#include "dvs/core/lens/lens_profile.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "dvs/core/sensors/sensor_error.hpp"
#include "test_files.hpp"

namespace dvs::core {
namespace {

std::string fixture(const std::string& name) {
  return std::string(DVS_TEST_DATA_DIR) + "/lens/" + name;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(LensProfile, ReadsAFisheyeProfileAndScalesItToTheVideo) {
  const LensProfile p = read_lens_profile(fixture("action_cam_wide_4k.json"));
  EXPECT_EQ(p.kind, LensKind::kFisheye);
  EXPECT_EQ(p.camera_brand, "Example");
  EXPECT_EQ(p.camera_model, "Action 1");
  EXPECT_EQ(p.lens_model, "Wide");
  EXPECT_EQ(p.calib_width, 3840);
  EXPECT_EQ(p.calib_height, 2160);
  ASSERT_TRUE(p.output_width);
  EXPECT_EQ(*p.output_width, 3840);
  ASSERT_TRUE(p.frame_readout_time_ms);
  EXPECT_DOUBLE_EQ(*p.frame_readout_time_ms, 15.8);
  ASSERT_EQ(p.distortion_coeffs.size(), 4u);
  EXPECT_DOUBLE_EQ(p.distortion_coeffs[1], -0.031);
  const LensModel hd = p.lens_for_frame(1920, 1080);
  EXPECT_EQ(hd.kind(), LensKind::kFisheye);
  EXPECT_DOUBLE_EQ(hd.intrinsics().fx, 1820.5 / 2);
  EXPECT_DOUBLE_EQ(hd.intrinsics().fy, 1818.9 / 2);
  EXPECT_DOUBLE_EQ(hd.intrinsics().cx, 1915.2 / 2);
  EXPECT_EQ(hd.coeffs()[3], -0.0021);
  // Another aspect ratio is refused with both sizes in the message.
  try {
    p.lens_for_frame(1440, 1080);
    FAIL() << "4:3 video accepted for a 16:9 profile";
  } catch (const LensProfileError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("action_cam_wide_4k.json"), std::string::npos) << m;
    EXPECT_NE(m.find("3840x2160"), std::string::npos) << m;
    EXPECT_NE(m.find("1440x1080"), std::string::npos) << m;
  }
}

TEST(LensProfile, ReadsTheOlderStandardLayoutAndADefaultFisheye) {
  const LensProfile s = read_lens_profile(fixture("phone_main_standard_4by3.json"));
  EXPECT_EQ(s.kind, LensKind::kRadialTangential);
  EXPECT_FALSE(s.frame_readout_time_ms);  // null
  EXPECT_DOUBLE_EQ(s.camera_matrix(0, 0), 3050.0);
  ASSERT_EQ(s.distortion_coeffs.size(), 5u);
  EXPECT_DOUBLE_EQ(s.distortion_coeffs[4], 0.12);
  EXPECT_NEAR(s.lens_for_frame(800, 600).intrinsics().fx, 3050.0 * 800 / 4032, 1e-9);
  const LensProfile d = read_lens_profile(fixture("drone_fisheye_2p7k.json"));
  EXPECT_EQ(d.kind, LensKind::kFisheye);  // no distortion_model: Gyroflow's default
  EXPECT_FALSE(d.output_width);
}

TEST(LensProfile, RoundTripsThroughTheWriterKeepingUnknownKeys) {
  testing::TempDir dir;
  for (const char* name :
       {"action_cam_wide_4k.json", "phone_main_standard_4by3.json", "drone_fisheye_2p7k.json"}) {
    const LensProfile a = read_lens_profile(fixture(name));
    const std::string out = dir.file(name);
    write_lens_profile(out, a);
    const LensProfile b = read_lens_profile(out);
    EXPECT_EQ(b.kind, a.kind) << name;
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.camera_brand, a.camera_brand);
    EXPECT_EQ(b.camera_model, a.camera_model);
    EXPECT_EQ(b.lens_model, a.lens_model);
    EXPECT_EQ(b.camera_setting, a.camera_setting);
    EXPECT_EQ(b.calib_width, a.calib_width);
    EXPECT_EQ(b.calib_height, a.calib_height);
    EXPECT_EQ(b.output_width, a.output_width);
    EXPECT_EQ(b.frame_readout_time_ms, a.frame_readout_time_ms);
    EXPECT_EQ(b.camera_matrix, a.camera_matrix);  // exact: 17-digit JSON numbers
    EXPECT_EQ(b.distortion_coeffs, a.distortion_coeffs);
    EXPECT_EQ(b.rms_error, a.rms_error);
    // Once written, a second round trip is byte-identical.
    EXPECT_EQ(format_lens_profile(b), format_lens_profile(a));
  }
  const LensProfile a = read_lens_profile(fixture("action_cam_wide_4k.json"));
  EXPECT_NE(format_lens_profile(a).find("\"calibrator_version\": \"dvs-fixture\""),
            std::string::npos);
}

TEST(LensProfile, AProfileMadeFromAModelGivesTheSameLensBack) {
  const LensModel lens = LensModel::fisheye({400, 401, 320, 181, 640, 360}, {0.1, -0.02, 0.003, 0});
  const LensProfile p =
      parse_lens_profile(format_lens_profile(lens_profile_from_model(lens, "x")), "x.json");
  EXPECT_EQ(p.lens().describe(), lens.describe());
}

// Each broken profile's message names the file and the field.
void expect_refused(const std::string& text, const std::string& field) {
  try {
    parse_lens_profile(text, "broken.json");
    FAIL() << "accepted: " << text;
  } catch (const LensProfileError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("broken.json"), std::string::npos) << m;
    EXPECT_NE(m.find(field), std::string::npos) << m;
  }
}

TEST(LensProfile, RefusesBadInputNamingTheFileAndField) {
  const std::string good = slurp(fixture("drone_fisheye_2p7k.json"));
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  expect_refused("{", "not valid JSON");
  expect_refused("[1, 2]", "JSON object");
  expect_refused(std::string(200, '[') + std::string(200, ']'), "nested");
  expect_refused(replaced("\"calib_dimension\"", "\"calib_dim\""), "calib_dimension");
  expect_refused(replaced("\"w\": 2704", "\"w\": -5"), "calib_dimension.w");
  expect_refused(replaced("\"w\": 2704", "\"w\": 27.5"), "calib_dimension.w");
  expect_refused(replaced("[[1210.0, 0.0, 1352.0]", "[[1210.0, 0.0]"), "camera_matrix[0]");
  expect_refused(replaced("[[1210.0, 0.0, 1352.0]", "[[-1210.0, 0.0, 1352.0]"), "camera_matrix");
  expect_refused(replaced("[[1210.0, 0.0, 1352.0]", "[[1210.0, 3.0, 1352.0]"), "skew");
  expect_refused(replaced("0.0009]", "0.0009, 0.1]"), "distortion_coeffs");
  expect_refused(replaced("0.0009]", "\"x\"]"), "distortion_coeffs[3]");
  expect_refused(replaced("\"use_opencv_fisheye\": true", "\"distortion_model\": \"poly5\""),
                 "poly5");
  expect_refused(replaced("\"camera_brand\": \"Example\"", "\"camera_brand\": 7"), "camera_brand");
  expect_refused(replaced("\"use_opencv_fisheye\": true", "\"frame_readout_time\": -3"),
                 "frame_readout_time");
  // A lens whose polynomial folds at the centre is not a lens.
  expect_refused(replaced("[0.031, 0.006, -0.004, 0.0009]", "[-1e6, 0, 0, 0]"), "folds");
  EXPECT_THROW(read_lens_profile("/nonexistent/dir/none.json"), LensProfileError);
}

}  // namespace
}  // namespace dvs::core
