#pragma once

#include <string>
#include <string_view>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/sensors/sensor_log_builder.hpp"

namespace dvs::core {

// dvs's own plain layout (stabilizer/core/src/sensors/FORMATS.md): one file, one record a line,
// the record's kind first; all times integer ns on the gyro clock, values in the camera frame
// (gyro: physical rates).
//   dvs-sensors,1
//   intrinsics,fx,fy,cx,cy,width,height
//   gyro,t_ns,wx,wy,wz
//   ois,t_ns,ox,oy
//   frame,t_start_ns,exposure_ns,readout_ns
// '#' starts a comment line. Kinds may interleave; each kind's times strictly increase.
class PlainCsvParser {
 public:
  PlainCsvParser(SensorLogBuilder& out, std::string file);
  void feed_line(std::string_view line);
  void finish();  // throws if the magic line never came

 private:
  SensorLogBuilder& out_;
  std::string file_;
  std::size_t line_ = 0;
  bool seen_magic_ = false;
};

SensorLog read_plain_csv(const std::string& path, const SensorLimits& limits = {},
                         SensorWarnings* warnings = nullptr);
SensorLog parse_plain_csv_text(std::string_view text, const std::string& name,
                               const SensorLimits& limits = {}, SensorWarnings* warnings = nullptr);
std::string format_plain_csv(const SensorLog& log);
// Written through dvs/core/io/output_file.hpp (temporary name, renamed when complete).
void write_plain_csv(const std::string& path, const SensorLog& log,
                     Overwrite policy = Overwrite::kYes);

}  // namespace dvs::core
