// Feeds arbitrary bytes to the Gyroflow .gcsv parser.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dvs/core/sensors/gcsv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    dvs::core::SensorWarnings warnings;
    dvs::core::parse_gcsv_text(text, "fuzz.gcsv", {}, &warnings);
  } catch (const dvs::core::SensorFormatError&) {
  }
  return 0;
}
