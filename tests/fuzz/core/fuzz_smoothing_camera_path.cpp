// Feeds arbitrary bytes to dvs_run's camera-path CSV parser.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dvs/core/sensors/sensor_error.hpp"
#include "dvs/core/smoothing/camera_path_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    dvs::core::smoothing::parse_camera_path_csv(text, "fuzz.csv");
  } catch (const dvs::core::SensorFormatError&) {
  }
  return 0;
}
