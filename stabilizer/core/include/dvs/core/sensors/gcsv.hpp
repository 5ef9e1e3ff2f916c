#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sensors/sensor_log_builder.hpp"

namespace dvs::core {

// Gyroflow .gcsv v1.3:
//   GYROFLOW IMU LOG            (or CAMERA IMU LOG)
//   key,value                   version, id, orientation, tscale, gscale, ascale, mscale,
//   ...                         frame_readout_time (ms), frame_readout_direction (0..3), others
//   t,gx,gy,gz[,ax,ay,az[,mx,my,mz]]   (first column may be "time")
//   rows of integers or decimals: t * tscale = s, g * gscale = rad/s, a * ascale = g.
// Time 0 is the video's first frame, shifted by GcsvOptions::time_offset_ns.
// Axes as Gyroflow reads them (axis_map.hpp): letter i of `orientation` names the column that feeds
// Gyroflow's axis i (x up, y left, z back), lowercase negated; the rates are right-handed. The
// parser hands out physical camera-frame rates (x right, y down, z forward). Rows may end in a
// comma (MotionCam); a key with an empty value keeps its default; frame_readout_direction 2 and 3
// are refused.
struct GcsvMetadata {
  std::string magic;  // first line
  std::string version;
  std::string id;
  std::string orientation = std::string(kGyroflowDefaultOrientation);  // when the file has none
  bool orientation_given = false;
  double tscale = 0.001;  // Gyroflow's default (ms)
  double gscale = 1.0;
  double ascale = 1.0;
  double mscale = 1.0;
  std::optional<double> frame_readout_time_ms;
  int frame_readout_direction = 0;  // 0 top->bottom, 1 bottom->top, 2 left->right, 3 right->left
  std::map<std::string, std::string> other;  // every other key, as written (lensprofile, ...)
  std::vector<std::string> columns;          // the header row
};

struct GcsvSample {
  TimeNs t_ns = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();  // rad/s, physical, camera frame
  std::optional<Eigen::Vector3d> accel;            // g, camera frame
  std::optional<Eigen::Vector3d> mag;              // scaled, camera frame
};

struct GcsvOptions {
  // Overrides the file's orientation string when set: v_camera = axis_map * v_file.
  std::optional<Eigen::Matrix3d> axis_map;
  TimeNs time_offset_ns = 0;  // added to every time
  SensorLimits limits;
};

struct GcsvLog {
  GcsvMetadata meta;
  SensorLog log;  // physical camera-frame gyro rates; no frames (they come from the video)
  std::vector<Eigen::Vector3d>
      accel;  // one per gyro sample when the file has accelerometer columns
};

// Incremental parser: feed lines in order; the builder receives the gyro samples.
class GcsvParser {
 public:
  GcsvParser(SensorLogBuilder& out, std::string file, GcsvOptions options = {});
  void feed_line(std::string_view line);
  // Throws if the file ended before the header row or without a sample.
  void finish();
  const GcsvMetadata& metadata() const { return meta_; }
  bool in_data() const { return state_ == State::kData; }
  const Eigen::Matrix3d& axis_map() const { return map_; }
  // Called for every accepted row with everything it held (accelerometer, magnetometer).
  std::function<void(const GcsvSample&)> on_sample;

 private:
  enum class State { kMagic, kMeta, kData };
  void parse_meta(std::string_view line, const LineRef& at);
  void parse_row(std::string_view line, const LineRef& at);

  SensorLogBuilder& out_;
  std::string file_;
  GcsvOptions options_;
  GcsvMetadata meta_;
  Eigen::Matrix3d map_ = Eigen::Matrix3d::Identity();
  State state_ = State::kMagic;
  std::size_t line_ = 0;
  std::size_t rows_ = 0;
  int accel_col_ = -1;
  int mag_col_ = -1;
};

GcsvLog read_gcsv(const std::string& path, const GcsvOptions& options = {},
                  SensorWarnings* warnings = nullptr);
GcsvLog parse_gcsv_text(std::string_view text, const std::string& name,
                        const GcsvOptions& options = {}, SensorWarnings* warnings = nullptr);

struct GcsvWriteOptions {
  std::string id = "dvs";
  // Gyroflow orientation of the columns written; the default stores camera-frame rates as they are.
  std::string orientation = std::string(kCameraFrameOrientation);
  std::optional<double> frame_readout_time_ms;
  int frame_readout_direction = 0;
  // Written as the `lensprofile` key when set (Gyroflow names a profile there; dvs_synth names
  // the NAME.lens.json it wrote). No comma, quote or line break (std::invalid_argument).
  std::optional<std::string> lens_profile;
};
// Writes log.gyro (physical camera-frame rad/s) as a .gcsv v1.3: times as integer ns (tscale 1e-9)
// relative to `time_zero_ns` (the first video frame), rates with 17 digits. accel, if not empty,
// must match log.gyro in length.
// Written through dvs/core/io/output_file.hpp (temporary name, renamed when complete).
void write_gcsv(const std::string& path, const SensorLog& log, const GcsvWriteOptions& options,
                TimeNs time_zero_ns = 0, const std::vector<Eigen::Vector3d>& accel = {},
                Overwrite policy = Overwrite::kYes);
std::string format_gcsv(const SensorLog& log, const GcsvWriteOptions& options,
                        TimeNs time_zero_ns = 0, const std::vector<Eigen::Vector3d>& accel = {});

}  // namespace dvs::core
