#include "dvs/core/sensors/plain_csv.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "dvs/core/sensors/text_fields.hpp"

namespace dvs::core {
namespace {

constexpr const char* kMagic = "dvs-sensors";

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void expect_count(const std::vector<std::string_view>& f, std::size_t n, const LineRef& at,
                  const char* layout) {
  if (f.size() != n) {
    throw_format_error(at, std::to_string(n) + " columns: " + layout,
                       std::to_string(f.size()) + " columns");
  }
}

}  // namespace

PlainCsvParser::PlainCsvParser(SensorLogBuilder& out, std::string file)
    : out_(out), file_(std::move(file)) {}

void PlainCsvParser::feed_line(std::string_view line) {
  const LineRef at{&file_, ++line_};
  const std::string_view t = trim(line);
  if (t.empty() || t.front() == '#') {
    return;
  }
  const auto f = split_fields(t, ',');
  if (!seen_magic_) {
    if (f.size() != 2 || f[0] != kMagic || f[1] != "1") {
      throw_format_error(at, "the first record 'dvs-sensors,1'", quote_field(t.substr(0, 40)));
    }
    seen_magic_ = true;
    return;
  }
  const std::string_view kind = f[0];
  if (kind == "gyro") {
    expect_count(f, 5, at, "gyro,t_ns,wx,wy,wz");
    GyroSample s;
    s.t_ns = parse_int64(f[1], at, "gyro t_ns");
    s.omega = {parse_finite_double(f[2], at, "wx in rad/s"),
               parse_finite_double(f[3], at, "wy in rad/s"),
               parse_finite_double(f[4], at, "wz in rad/s")};
    out_.add_gyro(s, at);
  } else if (kind == "ois") {
    expect_count(f, 4, at, "ois,t_ns,ox,oy");
    OisSample s;
    s.t_ns = parse_int64(f[1], at, "OIS t_ns");
    s.ox = parse_finite_double(f[2], at, "ox in px");
    s.oy = parse_finite_double(f[3], at, "oy in px");
    out_.add_ois(s, at);
  } else if (kind == "frame") {
    expect_count(f, 4, at, "frame,t_start_ns,exposure_ns,readout_ns");
    FrameTiming fr;
    fr.t_start_ns = parse_int64(f[1], at, "frame t_start_ns");
    fr.exposure_ns = parse_int64(f[2], at, "exposure_ns");
    fr.readout_ns = parse_int64(f[3], at, "readout_ns");
    out_.add_frame(fr, at);
  } else if (kind == "intrinsics") {
    expect_count(f, 7, at, "intrinsics,fx,fy,cx,cy,width,height");
    Intrinsics k;
    k.fx = parse_finite_double(f[1], at, "fx");
    k.fy = parse_finite_double(f[2], at, "fy");
    k.cx = parse_finite_double(f[3], at, "cx");
    k.cy = parse_finite_double(f[4], at, "cy");
    const auto w = parse_int64(f[5], at, "width");
    const auto h = parse_int64(f[6], at, "height");
    if (!(k.fx > 0 && k.fy > 0) || w < 1 || h < 1 || w > 65536 || h > 65536) {
      throw_format_error(at, "fx, fy > 0 and width, height within 1..65536",
                         std::string(t.substr(0, 60)));
    }
    k.width = static_cast<int>(w);
    k.height = static_cast<int>(h);
    if (out_.log().intrinsics) {
      throw_format_error(at, "one intrinsics record", "a second one");
    }
    out_.set_intrinsics(k);
  } else {
    throw_format_error(at, "a record kind gyro, ois, frame or intrinsics",
                       quote_field(kind.substr(0, 40)));
  }
}

void PlainCsvParser::finish() {
  if (!seen_magic_) {
    throw SensorFormatError(file_, 0, "the record 'dvs-sensors,1'", "no records");
  }
}

SensorLog read_plain_csv(const std::string& path, const SensorLimits& limits,
                         SensorWarnings* warnings) {
  SensorLogBuilder builder(path, limits, warnings);
  PlainCsvParser parser(builder, path);
  for_each_line(path, limits, [&](std::string_view line, std::size_t) { parser.feed_line(line); });
  parser.finish();
  return builder.take();
}

SensorLog parse_plain_csv_text(std::string_view text, const std::string& name,
                               const SensorLimits& limits, SensorWarnings* warnings) {
  SensorLogBuilder builder(name, limits, warnings);
  PlainCsvParser parser(builder, name);
  for_each_line_in(text, [&](std::string_view line, std::size_t) { parser.feed_line(line); });
  parser.finish();
  return builder.take();
}

std::string format_plain_csv(const SensorLog& log) {
  std::string out = std::string(kMagic) + ",1\n";
  if (log.intrinsics) {
    const Intrinsics& k = *log.intrinsics;
    out += "intrinsics," + exact(k.fx) + "," + exact(k.fy) + "," + exact(k.cx) + "," + exact(k.cy) +
           "," + std::to_string(k.width) + "," + std::to_string(k.height) + "\n";
  }
  for (const FrameTiming& f : log.frames) {
    out += "frame," + std::to_string(f.t_start_ns) + "," + std::to_string(f.exposure_ns) + "," +
           std::to_string(f.readout_ns) + "\n";
  }
  for (const OisSample& s : log.ois) {
    out += "ois," + std::to_string(s.t_ns) + "," + exact(s.ox) + "," + exact(s.oy) + "\n";
  }
  for (const GyroSample& s : log.gyro) {
    out += "gyro," + std::to_string(s.t_ns) + "," + exact(s.omega.x()) + "," + exact(s.omega.y()) +
           "," + exact(s.omega.z()) + "\n";
  }
  return out;
}

void write_plain_csv(const std::string& path, const SensorLog& log, Overwrite policy) {
  write_file_safely(path, format_plain_csv(log), policy);
}

}  // namespace dvs::core
