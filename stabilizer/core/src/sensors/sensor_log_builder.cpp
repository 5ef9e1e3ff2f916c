#include "dvs/core/sensors/sensor_log_builder.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace dvs::core {
namespace {

std::string ns_text(TimeNs t) {
  return std::to_string(t) + " ns";
}

}  // namespace

SensorLogBuilder::SensorLogBuilder(std::string source, SensorLimits limits,
                                   SensorWarnings* warnings)
    : limits_(limits), warnings_(warnings) {
  log_.source = std::move(source);
}

void SensorLogBuilder::warn(const LineRef& at, std::string message) {
  if (warnings_ != nullptr) {
    warnings_->push_back({at.file_name(), at.line, std::move(message)});
  }
}

bool SensorLogBuilder::check_time(bool has_prev, TimeNs prev, TimeNs t, bool same_values,
                                  TimeNs max_gap, const char* stream, const LineRef& at) {
  if (!has_prev) {
    return true;
  }
  if (t == prev) {
    if (same_values) {
      warn(at, std::string("dropped an exact duplicate ") + stream + " sample at " + ns_text(t));
      return false;
    }
    throw_format_error(at,
                       std::string(stream) + " time strictly after the previous " + ns_text(prev) +
                           " (a repeated time with different values)",
                       ns_text(t));
  }
  if (t < prev) {
    throw_format_error(
        at, std::string(stream) + " time strictly after the previous " + ns_text(prev), ns_text(t));
  }
  // t > prev here; the difference can still overflow for times of opposite signs.
  const bool overflow = prev < 0 && t > prev + std::numeric_limits<TimeNs>::max();
  if (overflow || t - prev > max_gap) {
    const std::string what = std::string(stream) + " gap of at most " + ns_text(max_gap);
    const std::string found = overflow ? std::string("an overflowing gap") : ns_text(t - prev);
    if (limits_.gap_policy == GapPolicy::kError) {
      throw_format_error(at, what, found);
    }
    warn(at, "kept a " + found + " " + stream + " gap (limit " + ns_text(max_gap) + ")");
  }
  return true;
}

bool SensorLogBuilder::add_gyro(const GyroSample& s, const LineRef& at) {
  if (!s.omega.allFinite()) {
    throw_format_error(at, "finite angular rates", "NaN or Inf");
  }
  if (s.omega.cwiseAbs().maxCoeff() > limits_.max_gyro_rad_s) {
    std::ostringstream found;
    found << "(" << s.omega.x() << ", " << s.omega.y() << ", " << s.omega.z() << ") rad/s";
    std::ostringstream what;
    what << "angular rates within +-" << limits_.max_gyro_rad_s
         << " rad/s after the file's scale (a gyro log in deg/s needs its scale)";
    throw_format_error(at, what.str(), found.str());
  }
  if (!check_time(n_gyro_ > 0, last_gyro_.t_ns, s.t_ns, n_gyro_ > 0 && s.omega == last_gyro_.omega,
                  limits_.max_gyro_gap_ns, "gyro", at)) {
    return false;
  }
  ++n_gyro_;
  last_gyro_ = s;
  if (keep_) {
    log_.gyro.push_back(s);
  }
  if (on_gyro) {
    on_gyro(s);
  }
  return true;
}

bool SensorLogBuilder::add_ois(const OisSample& s, const LineRef& at) {
  if (!std::isfinite(s.ox) || !std::isfinite(s.oy)) {
    throw_format_error(at, "finite OIS offsets", "NaN or Inf");
  }
  if (!check_time(n_ois_ > 0, last_ois_.t_ns, s.t_ns,
                  n_ois_ > 0 && s.ox == last_ois_.ox && s.oy == last_ois_.oy,
                  limits_.max_ois_gap_ns, "OIS", at)) {
    return false;
  }
  ++n_ois_;
  last_ois_ = s;
  if (keep_) {
    log_.ois.push_back(s);
  }
  if (on_ois) {
    on_ois(s);
  }
  return true;
}

bool SensorLogBuilder::add_frame(const FrameTiming& f, const LineRef& at) {
  // A negative readout is a bottom-to-top sensor (FrameTiming).
  if (f.exposure_ns < 0 || f.readout_ns < -1'000'000'000 || f.readout_ns > 1'000'000'000) {
    throw_format_error(at, "a non-negative exposure and a readout within +-1 s",
                       ns_text(f.exposure_ns) + " / " + ns_text(f.readout_ns));
  }
  if (!check_time(n_frame_ > 0, last_frame_.t_start_ns, f.t_start_ns,
                  n_frame_ > 0 && f.exposure_ns == last_frame_.exposure_ns &&
                      f.readout_ns == last_frame_.readout_ns,
                  limits_.max_frame_gap_ns, "frame", at)) {
    return false;
  }
  ++n_frame_;
  last_frame_ = f;
  if (keep_) {
    log_.frames.push_back(f);
  }
  if (on_frame) {
    on_frame(f);
  }
  return true;
}

void for_each_line_in(std::string_view text,
                      const std::function<void(std::string_view, std::size_t)>& line_fn) {
  std::size_t number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    const bool last = end == std::string_view::npos;
    if (last) {
      end = text.size();
    }
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    line_fn(line, ++number);
    start = end + 1;
  }
}

void for_each_line(const std::string& path, const SensorLimits& limits,
                   const std::function<void(std::string_view, std::size_t)>& line_fn) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // What the path is, when it is not a file: file_size's own text for a FIFO is "Operation not
  // supported", and a folder would read as a missing file.
  const fs::file_status st = fs::status(path, ec);
  if (!ec && fs::exists(st) && !fs::is_regular_file(st)) {
    throw SensorFormatError(path, 0, "a readable file",
                            fs::is_directory(st) ? "a folder"
                            : fs::is_fifo(st)    ? "a FIFO (named pipe)"
                            : fs::is_socket(st)  ? "a socket"
                            : fs::is_character_file(st) || fs::is_block_file(st)
                                ? "a device"
                                : "a special file");
  }
  const auto size = fs::file_size(path, ec);
  if (ec) {
    throw SensorFormatError(path, 0, "a readable file", ec.message());
  }
  if (size == 0) {
    throw SensorFormatError(path, 0, "a non-empty file", "0 bytes");
  }
  if (size > limits.max_file_bytes) {
    throw SensorFormatError(path, 0,
                            "a file of at most " + std::to_string(limits.max_file_bytes) +
                                " bytes (SensorLimits::max_file_bytes)",
                            std::to_string(size) + " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw SensorFormatError(path, 0, "a readable file", "open failed");
  }
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) {
    throw SensorFormatError(path, 0, std::to_string(size) + " bytes", "a short read");
  }
  for_each_line_in(text, line_fn);
}

}  // namespace dvs::core
