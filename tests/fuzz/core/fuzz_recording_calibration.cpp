// Feeds arbitrary bytes to the calibration-file parser (dvs-calibration,1).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dvs/core/recording/calibration.hpp"
#include "dvs/core/sensors/sensor_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const dvs::core::Calibration c = dvs::core::parse_calibration_text(text, "fuzz.calib.txt");
    // What parses must survive its own writer.
    dvs::core::parse_calibration_text(dvs::core::format_calibration(c), "again.calib.txt");
  } catch (const dvs::core::SensorFormatError&) {
  }
  return 0;
}
