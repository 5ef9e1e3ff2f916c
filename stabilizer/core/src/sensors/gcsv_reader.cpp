#include <cmath>
#include <stdexcept>

#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sensors/gcsv.hpp"
#include "dvs/core/sensors/plausibility.hpp"
#include "dvs/core/sensors/text_fields.hpp"

namespace dvs::core {
namespace {

// tscale as an exact power of ten (1, 0.001, 1e-6, ...) lets times scale without rounding.
std::optional<int> power_of_ten_exponent(double scale) {
  // Literals, not pow(): the parsed "0.001" is the double nearest 10^-3, as is this literal.
  constexpr double kPowers[] = {1e-12, 1e-11, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5,
                                1e-4,  1e-3,  1e-2,  1e-1, 1e0,  1e1,  1e2,  1e3};
  for (int i = 0; i < 16; ++i) {
    if (scale == kPowers[i]) {
      return i - 12;
    }
  }
  return std::nullopt;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') {
      c = static_cast<char>(c - 'A' + 'a');
    }
  }
  return out;
}

}  // namespace

GcsvParser::GcsvParser(SensorLogBuilder& out, std::string file, GcsvOptions options)
    : out_(out), file_(std::move(file)), options_(std::move(options)) {}

void GcsvParser::feed_line(std::string_view line) {
  const LineRef at{&file_, ++line_};
  if (state_ == State::kMagic) {
    std::string_view magic = trim(line);
    if (magic.size() >= 3 && static_cast<unsigned char>(magic[0]) == 0xEF &&
        static_cast<unsigned char>(magic[1]) == 0xBB &&
        static_cast<unsigned char>(magic[2]) == 0xBF) {
      magic.remove_prefix(3);  // UTF-8 byte order mark
    }
    if (magic != "GYROFLOW IMU LOG" && magic != "CAMERA IMU LOG") {
      throw_format_error(at, "the first line 'GYROFLOW IMU LOG' or 'CAMERA IMU LOG'",
                         quote_field(magic.substr(0, 40)));
    }
    meta_.magic = std::string(magic);
    state_ = State::kMeta;
    return;
  }
  if (trim(line).empty()) {
    return;
  }
  if (state_ == State::kMeta) {
    parse_meta(line, at);
  } else {
    parse_row(line, at);
  }
}

void GcsvParser::parse_meta(std::string_view line, const LineRef& at) {
  const auto fields = split_fields(line, ',');
  const std::string key = lower(fields[0]);
  if (key == "t" || key == "time") {
    for (const auto f : fields) {
      meta_.columns.emplace_back(lower(f));
    }
    if (meta_.columns.back().empty()) {
      meta_.columns.pop_back();  // a trailing comma, as on the rows of the same loggers
    }
    const auto& c = meta_.columns;
    const auto col_is = [&](std::size_t i, const char* name) {
      return i < c.size() && c[i] == name;
    };
    if (!(col_is(1, "gx") && col_is(2, "gy") && col_is(3, "gz"))) {
      throw_format_error(at, "the header t,gx,gy,gz[,ax,ay,az[,mx,my,mz]]",
                         quote_field(line.substr(0, 60)));
    }
    std::size_t next = 4;
    if (col_is(4, "ax") && col_is(5, "ay") && col_is(6, "az")) {
      accel_col_ = 4;
      next = 7;
    }
    if (col_is(next, "mx") && col_is(next + 1, "my") && col_is(next + 2, "mz")) {
      mag_col_ = static_cast<int>(next);
      next += 3;
    }
    if (next != c.size()) {
      throw_format_error(at, "the header t,gx,gy,gz[,ax,ay,az[,mx,my,mz]]",
                         "unexpected column '" + c[next] + "'");
    }
    try {
      map_ =
          options_.axis_map ? *options_.axis_map : camera_map_from_orientation(meta_.orientation);
    } catch (const std::invalid_argument& e) {
      throw_format_error(at, "a valid orientation before the header", e.what());
    }
    state_ = State::kData;
    return;
  }
  if (fields.size() < 2) {
    throw_format_error(at, "a 'key,value' line or the header row t,gx,gy,gz",
                       quote_field(line.substr(0, 60)));
  }
  // A value may itself hold commas (e.g. a note); keep everything after the first one.
  const std::string value(trim(line.substr(line.find(',') + 1)));
  if (value.empty()) {
    // Loggers write known keys with nothing after the comma (`mscale,`): the default stands.
    meta_.other.emplace(key, value);
    return;
  }
  const auto scale = [&](const char* what) {
    const double v = parse_finite_double(value, at, what);
    if (!(v > 0.0)) {
      throw_format_error(at, std::string(what) + " > 0", value);
    }
    return v;
  };
  if (key == "version") {
    meta_.version = value;
  } else if (key == "id") {
    meta_.id = value;
  } else if (key == "orientation") {
    Eigen::Matrix3d m;
    try {
      m = camera_map_from_orientation(value);
    } catch (const std::invalid_argument& e) {
      throw_format_error(at, "an orientation like YxZ", quote_field(value));
    }
    if (!is_proper_rotation(m)) {
      // As a calibration file's orientation: physical rates never need a mirror.
      throw_format_error(at,
                         "an orientation that is a proper rotation (an odd number of swaps or "
                         "negations is a reflection: the rates would have the wrong sign "
                         "convention)",
                         quote_field(value) + " (determinant -1)");
    }
    meta_.orientation = value;
    meta_.orientation_given = true;
  } else if (key == "tscale") {
    meta_.tscale = scale("tscale");
  } else if (key == "gscale") {
    meta_.gscale = scale("gscale");
  } else if (key == "ascale") {
    meta_.ascale = scale("ascale");
  } else if (key == "mscale") {
    meta_.mscale = scale("mscale");
  } else if (key == "frame_readout_time") {
    const double ms = parse_finite_double(value, at, "frame_readout_time in ms");
    if (ms < 0.0 || ms > 1000.0) {
      throw_format_error(at, "frame_readout_time within 0..1000 ms", value);
    }
    meta_.frame_readout_time_ms = ms;
  } else if (key == "frame_readout_direction") {
    const auto d = parse_int64(value, at, "frame_readout_direction");
    if (d < 0 || d > 3) {
      throw_format_error(at, "frame_readout_direction 0, 1, 2 or 3", value);
    }
    if (d >= 2) {
      throw_format_error(at,
                         "frame_readout_direction 0 (top to bottom) or 1 (bottom to top); "
                         "column-wise rolling shutters (2, 3) are not supported yet",
                         value);
    }
    meta_.frame_readout_direction = static_cast<int>(d);
  } else {
    meta_.other[key] = value;
  }
}

void GcsvParser::parse_row(std::string_view line, const LineRef& at) {
  auto fields = split_fields(line, ',');
  // Some loggers (MotionCam) end every row with a comma.
  if (fields.size() == meta_.columns.size() + 1 && fields.back().empty()) {
    fields.pop_back();
  }
  if (fields.size() != meta_.columns.size()) {
    throw_format_error(at, std::to_string(meta_.columns.size()) + " columns as in the header",
                       std::to_string(fields.size()) + " columns");
  }
  GcsvSample s;
  const auto exact = power_of_ten_exponent(meta_.tscale);
  if (exact) {
    s.t_ns = parse_decimal_scaled(fields[0], 9 + *exact, at, "time t (raw units of tscale)");
  } else {
    s.t_ns =
        seconds_to_ns(parse_finite_double(fields[0], at, "time t") * meta_.tscale, at, "time t");
  }
  if (__builtin_add_overflow(s.t_ns, options_.time_offset_ns, &s.t_ns)) {
    throw_format_error(at, "a time within int64 ns after the offset", "overflow");
  }
  const auto vec = [&](int col, double scale, const char* what) {
    Eigen::Vector3d raw;
    for (int k = 0; k < 3; ++k) {
      raw[k] = parse_finite_double(fields[static_cast<std::size_t>(col + k)], at, what) * scale;
    }
    if (!raw.allFinite()) {
      throw_format_error(at, std::string(what) + " finite after scaling", "overflow");
    }
    return Eigen::Vector3d(map_ * raw);
  };
  s.gyro = vec(1, meta_.gscale, "gyro rate");
  if (accel_col_ >= 0) {
    s.accel = vec(accel_col_, meta_.ascale, "acceleration");
  }
  if (mag_col_ >= 0) {
    s.mag = vec(mag_col_, meta_.mscale, "magnetometer");
  }
  if (out_.add_gyro(GyroSample{s.t_ns, s.gyro}, at)) {
    ++rows_;
    if (on_sample) {
      on_sample(s);
    }
  }
}

void GcsvParser::finish() {
  if (state_ != State::kData) {
    throw SensorFormatError(file_, 0, "a .gcsv with magic line, metadata and header row",
                            state_ == State::kMagic ? "no lines" : "no header row t,gx,gy,gz");
  }
  if (rows_ == 0) {
    throw SensorFormatError(file_, 0, "at least one sample row", "none");
  }
}

namespace {

GcsvLog run_gcsv(const std::string& name, const GcsvOptions& options, SensorWarnings* warnings,
                 const std::function<void(GcsvParser&)>& feed) {
  SensorLogBuilder builder(name, options.limits, warnings);
  GcsvParser parser(builder, name, options);
  GcsvLog out;
  bool has_accel = false;
  parser.on_sample = [&](const GcsvSample& s) {
    if (s.accel) {
      has_accel = true;
      out.accel.push_back(*s.accel);
    }
  };
  feed(parser);
  parser.finish();
  out.meta = parser.metadata();
  out.log = builder.take();
  if (!has_accel) {
    out.accel.clear();
  }
  return out;
}

}  // namespace

GcsvLog read_gcsv(const std::string& path, const GcsvOptions& options, SensorWarnings* warnings) {
  return run_gcsv(path, options, warnings, [&](GcsvParser& p) {
    for_each_line(path, options.limits,
                  [&](std::string_view line, std::size_t) { p.feed_line(line); });
  });
}

GcsvLog parse_gcsv_text(std::string_view text, const std::string& name, const GcsvOptions& options,
                        SensorWarnings* warnings) {
  return run_gcsv(name, options, warnings, [&](GcsvParser& p) {
    for_each_line_in(text, [&](std::string_view line, std::size_t) { p.feed_line(line); });
  });
}

}  // namespace dvs::core
