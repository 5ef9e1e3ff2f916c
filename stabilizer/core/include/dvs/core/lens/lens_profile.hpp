#pragma once

#include <Eigen/Core>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/lens/lens_model.hpp"

namespace dvs::core {

// Gyroflow lens profiles (the JSON files of Gyroflow's lens database and its calibrator):
//
//   {
//     "name": "...", "camera_brand": "...", "camera_model": "...", "lens_model": "...",
//     "camera_setting": "...", "note": "...", "calibrated_by": "...",
//     "calib_dimension": {"w": 3840, "h": 2160},      the size the calibration was made at
//     "output_dimension": {"w": 3840, "h": 2160},     optional
//     "frame_readout_time": 15.8,                     optional, ms (null = unknown)
//     "distortion_model": "opencv_fisheye",           optional; absent: "use_opencv_standard"
//                                                     true means opencv_standard, else fisheye
//     "fisheye_params": {"RMS_error": 0.5,
//                        "camera_matrix": [[fx, 0, cx], [0, fy, cy], [0, 0, 1]],
//                        "distortion_coeffs": [k1, k2, k3, k4]},
//     "calib_params": {...}                           older profiles' opencv_standard
//   }                                                 coefficients (k1, k2, p1, p2[, k3])
//
// Supported models: opencv_fisheye (4 coefficients) and opencv_standard (k1, k2, p1, p2, k3; 4
// are read with k3 = 0). Every other key is kept as written and written back (round trip).
class LensProfileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LensProfile {
  std::string source;  // the file (or name) it was read from, for messages
  std::string name, camera_brand, camera_model, lens_model, camera_setting, note, calibrated_by;
  LensKind kind = LensKind::kFisheye;
  int calib_width = 0;
  int calib_height = 0;
  std::optional<int> output_width, output_height;
  std::optional<double> frame_readout_time_ms;
  std::optional<double> rms_error;
  Eigen::Matrix3d camera_matrix = Eigen::Matrix3d::Identity();
  std::vector<double> distortion_coeffs;  // 4 (fisheye) or 5 (k1, k2, p1, p2, k3)
  // The whole document as read (compact JSON), so that keys dvs does not use survive a write.
  std::string document;

  // The lens at the calibration size.
  LensModel lens() const;
  // The lens for a video of w x h. The aspect ratio must match the calibration's (within 0.5%);
  // otherwise this throws LensProfileError naming both sizes (a crop or another sensor mode
  // would need another profile, not a stretch).
  LensModel lens_for_frame(int w, int h) const;
};

// Throws LensProfileError: "<source>: field '<path>': <what was expected>, got ...".
LensProfile parse_lens_profile(std::string_view text, const std::string& source);
LensProfile read_lens_profile(const std::string& path);
// Pretty-printed JSON (2-space indent); parse_lens_profile(format_lens_profile(p)) == p.
std::string format_lens_profile(const LensProfile& profile);
// Written through dvs/core/io/output_file.hpp (temporary name, renamed when complete).
void write_lens_profile(const std::string& path, const LensProfile& profile,
                        Overwrite policy = Overwrite::kYes);
// A profile for `lens` (what dvs_synth writes next to a clip it rendered through that lens).
LensProfile lens_profile_from_model(const LensModel& lens, const std::string& name);

}  // namespace dvs::core
