#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "dvs/core/sensors/sensor_log_builder.hpp"

namespace dvs::core {

// The real phone capture of shared/data/phone-capture-20200109 (lhaippp/gyro-video-stabilization):
//   gyro.txt        rows "wx,wy,wz,t": rad/s in the device frame, t in seconds;
//   framestamp.txt  one frame start time in seconds per row, same clock as the gyro.
// Times become ns by exact decimal scaling (see parse_decimal_scaled).
struct PhoneCaptureOptions {
  // Device -> camera frame (physical rates). Identity by default: the format does not say;
  // tests/data/phone/phone-capture-20200109.calib.txt (see SYNC.md) gives the map the
  // time sync found for this capture.
  Eigen::Matrix3d axis_map = Eigen::Matrix3d::Identity();
  // Added to every gyro time (ns): the gyro-to-video offset, once known.
  TimeNs gyro_time_offset_ns = 0;
  TimeNs readout_ns = 33'312'000;  // the source's figure (unverified there)
  TimeNs exposure_ns = 0;          // not logged
  // Intrinsics of the 800x600 frames, from the source.
  Intrinsics intrinsics{573.8534, 575.0448, 406.0101, 309.0112, 800, 600};
  SensorLimits limits;
};

// Live feeds: one line at a time into a builder (shares all validation with the file readers).
class PhoneGyroParser {
 public:
  PhoneGyroParser(SensorLogBuilder& out, std::string file, const PhoneCaptureOptions& options);
  void feed_line(std::string_view line);  // empty and blank lines are skipped

 private:
  SensorLogBuilder& out_;
  std::string file_;
  Eigen::Matrix3d map_;
  TimeNs offset_ns_;
  std::size_t line_ = 0;
};

class PhoneFramestampParser {
 public:
  PhoneFramestampParser(SensorLogBuilder& out, std::string file,
                        const PhoneCaptureOptions& options);
  void feed_line(std::string_view line);

 private:
  SensorLogBuilder& out_;
  std::string file_;
  TimeNs readout_ns_;
  TimeNs exposure_ns_;
  std::size_t line_ = 0;
};

// Reads <folder>/gyro.txt and <folder>/framestamp.txt.
SensorLog read_phone_capture(const std::string& folder, const PhoneCaptureOptions& options = {},
                             SensorWarnings* warnings = nullptr);
// Either file alone, into `out`.
void read_phone_gyro(const std::string& path, SensorLogBuilder& out,
                     const PhoneCaptureOptions& options = {});
void read_phone_framestamps(const std::string& path, SensorLogBuilder& out,
                            const PhoneCaptureOptions& options = {});

}  // namespace dvs::core
