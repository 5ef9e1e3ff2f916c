// Feeds arbitrary bytes to the dvs plain CSV parser; what parses must survive a round trip.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "dvs/core/sensors/plain_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  dvs::core::SensorLog log;
  try {
    dvs::core::SensorLimits limits;
    limits.gap_policy = dvs::core::GapPolicy::kWarn;
    dvs::core::SensorWarnings warnings;
    log = dvs::core::parse_plain_csv_text(text, "fuzz.csv", limits, &warnings);
  } catch (const dvs::core::SensorFormatError&) {
    return 0;
  }
  dvs::core::SensorLimits limits;
  limits.gap_policy = dvs::core::GapPolicy::kWarn;
  const auto back = dvs::core::parse_plain_csv_text(dvs::core::format_plain_csv(log), "rt", limits);
  if (back.gyro.size() != log.gyro.size() || back.frames.size() != log.frames.size() ||
      back.ois.size() != log.ois.size()) {
    std::abort();
  }
  for (std::size_t i = 0; i < log.gyro.size(); ++i) {
    if (back.gyro[i].t_ns != log.gyro[i].t_ns || back.gyro[i].omega != log.gyro[i].omega) {
      std::abort();
    }
  }
  return 0;
}
