// Feeds arbitrary bytes to the Middlebury .flo parser.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dvs/core/sensors/flo.hpp"
#include "dvs/core/sensors/sensor_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    dvs::core::parse_flo(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.flo");
  } catch (const dvs::core::SensorFormatError&) {
  }
  return 0;
}
