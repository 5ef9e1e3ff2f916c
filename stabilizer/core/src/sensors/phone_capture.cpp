#include "dvs/core/sensors/phone_capture.hpp"

#include "dvs/core/sensors/text_fields.hpp"

namespace dvs::core {
namespace {

bool is_blank_line(std::string_view line) {
  return trim(line).empty();
}

}  // namespace

PhoneGyroParser::PhoneGyroParser(SensorLogBuilder& out, std::string file,
                                 const PhoneCaptureOptions& options)
    : out_(out),
      file_(std::move(file)),
      map_(options.axis_map),
      offset_ns_(options.gyro_time_offset_ns) {}

void PhoneGyroParser::feed_line(std::string_view line) {
  const LineRef at{&file_, ++line_};
  if (is_blank_line(line)) {
    return;
  }
  const auto fields = split_fields(line, ',');
  if (fields.size() != 4) {
    throw_format_error(at, "4 comma-separated columns wx,wy,wz,t",
                       std::to_string(fields.size()) + " columns");
  }
  // Braced init parses left to right, so the first bad field is the one reported.
  const Eigen::Vector3d raw{parse_finite_double(fields[0], at, "wx in rad/s"),
                            parse_finite_double(fields[1], at, "wy in rad/s"),
                            parse_finite_double(fields[2], at, "wz in rad/s")};
  GyroSample s;
  s.t_ns = parse_decimal_scaled(fields[3], 9, at, "time t in seconds");
  if (__builtin_add_overflow(s.t_ns, offset_ns_, &s.t_ns)) {
    throw_format_error(at, "a time that stays within int64 ns after the gyro offset", "overflow");
  }
  s.omega = map_ * raw;
  out_.add_gyro(s, at);
}

PhoneFramestampParser::PhoneFramestampParser(SensorLogBuilder& out, std::string file,
                                             const PhoneCaptureOptions& options)
    : out_(out),
      file_(std::move(file)),
      readout_ns_(options.readout_ns),
      exposure_ns_(options.exposure_ns) {}

void PhoneFramestampParser::feed_line(std::string_view line) {
  const LineRef at{&file_, ++line_};
  if (is_blank_line(line)) {
    return;
  }
  const auto fields = split_fields(line, ',');
  if (fields.size() != 1) {
    throw_format_error(at, "1 column: the frame start time in seconds",
                       std::to_string(fields.size()) + " columns");
  }
  FrameTiming f;
  f.t_start_ns = parse_decimal_scaled(fields[0], 9, at, "frame start time in seconds");
  f.readout_ns = readout_ns_;
  f.exposure_ns = exposure_ns_;
  out_.add_frame(f, at);
}

void read_phone_gyro(const std::string& path, SensorLogBuilder& out,
                     const PhoneCaptureOptions& options) {
  PhoneGyroParser parser(out, path, options);
  const std::size_t before = out.gyro_count();
  for_each_line(path, options.limits,
                [&](std::string_view line, std::size_t) { parser.feed_line(line); });
  if (out.gyro_count() == before) {
    throw SensorFormatError(path, 0, "at least one gyro row wx,wy,wz,t", "none");
  }
}

void read_phone_framestamps(const std::string& path, SensorLogBuilder& out,
                            const PhoneCaptureOptions& options) {
  PhoneFramestampParser parser(out, path, options);
  const std::size_t before = out.frame_count();
  for_each_line(path, options.limits,
                [&](std::string_view line, std::size_t) { parser.feed_line(line); });
  if (out.frame_count() == before) {
    throw SensorFormatError(path, 0, "at least one frame start time", "none");
  }
}

SensorLog read_phone_capture(const std::string& folder, const PhoneCaptureOptions& options,
                             SensorWarnings* warnings) {
  SensorLogBuilder builder(folder, options.limits, warnings);
  read_phone_gyro(folder + "/gyro.txt", builder, options);
  read_phone_framestamps(folder + "/framestamp.txt", builder, options);
  builder.set_intrinsics(options.intrinsics);
  return builder.take();
}

}  // namespace dvs::core
