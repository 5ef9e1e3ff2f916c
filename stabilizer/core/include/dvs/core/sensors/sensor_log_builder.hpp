#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "dvs/core/sensors/sensor_error.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

enum class GapPolicy {
  kError,  // a gap longer than the limit is a SensorFormatError
  kWarn,   // it is kept, with a warning
};

// Limits every reader enforces. The defaults suit phones and action cameras.
struct SensorLimits {
  // Files larger than this are refused before reading (a log of 256 MiB is ~5 h of 1 kHz gyro).
  std::uintmax_t max_file_bytes = std::uintmax_t{256} << 20;
  TimeNs max_gyro_gap_ns = 100'000'000;     // 100 ms
  TimeNs max_ois_gap_ns = 200'000'000;      // 200 ms
  TimeNs max_frame_gap_ns = 2'000'000'000;  // 2 s
  // Angular rates beyond this are refused: no camera gyro measures them (phone gyros saturate
  // near 35 rad/s), so they are a wrong scale or a damaged file, never a real motion.
  double max_gyro_rad_s = 1000.0;
  GapPolicy gap_policy = GapPolicy::kError;
};

// The one validation path of every reader, batch or live: samples arrive one at a time with the
// line they came from. Times must strictly increase per stream. A sample that repeats the previous
// one exactly (same time, same values) is dropped with a warning; a repeated time with different
// values, a time going back, or a gap over the limit (under GapPolicy::kError) throws.
// Non-finite values throw (parsers refuse them already; this guards programmatic feeds), and so
// do angular rates beyond SensorLimits::max_gyro_rad_s.
class SensorLogBuilder {
 public:
  explicit SensorLogBuilder(std::string source, SensorLimits limits = {},
                            SensorWarnings* warnings = nullptr);

  // Live use: called for every accepted sample. With keep_samples(false) the builder keeps only
  // the last sample of each stream (for validation), so memory stays bounded.
  std::function<void(const GyroSample&)> on_gyro;
  std::function<void(const OisSample&)> on_ois;
  std::function<void(const FrameTiming&)> on_frame;
  void keep_samples(bool keep) { keep_ = keep; }

  // Each returns false when the sample was dropped as an exact duplicate.
  bool add_gyro(const GyroSample& s, const LineRef& at);
  bool add_ois(const OisSample& s, const LineRef& at);
  bool add_frame(const FrameTiming& f, const LineRef& at);
  void set_intrinsics(const Intrinsics& k) { log_.intrinsics = k; }

  void warn(const LineRef& at, std::string message);
  const SensorLimits& limits() const { return limits_; }
  const SensorLog& log() const { return log_; }
  SensorLog& mutable_log() { return log_; }
  SensorLog take() { return std::move(log_); }
  std::size_t gyro_count() const { return n_gyro_; }
  std::size_t ois_count() const { return n_ois_; }
  std::size_t frame_count() const { return n_frame_; }

 private:
  // Shared monotonic/gap check; returns false for an exact duplicate.
  bool check_time(bool has_prev, TimeNs prev, TimeNs t, bool same_values, TimeNs max_gap,
                  const char* stream, const LineRef& at);

  SensorLog log_;
  SensorLimits limits_;
  SensorWarnings* warnings_;
  bool keep_ = true;
  std::size_t n_gyro_ = 0, n_ois_ = 0, n_frame_ = 0;
  GyroSample last_gyro_;
  OisSample last_ois_;
  FrameTiming last_frame_;
};

// Reads a whole text file after checking that it exists, is not empty and is within
// limits.max_file_bytes, then hands each line (without '\n' or a trailing '\r') to `line_fn` with
// its 1-based number.
void for_each_line(const std::string& path, const SensorLimits& limits,
                   const std::function<void(std::string_view line, std::size_t number)>& line_fn);
// Same on a buffer already in memory (fuzzers, live feeds); `name` is used in messages.
void for_each_line_in(
    std::string_view text,
    const std::function<void(std::string_view line, std::size_t number)>& line_fn);

}  // namespace dvs::core
