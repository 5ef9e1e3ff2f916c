// Feeds arbitrary bytes to the phone-capture gyro and framestamp line parsers.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dvs/core/sensors/phone_capture.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    dvs::core::SensorLogBuilder gyro("fuzz");
    dvs::core::PhoneGyroParser gp(gyro, "fuzz", {});
    dvs::core::for_each_line_in(text, [&](std::string_view l, std::size_t) { gp.feed_line(l); });
  } catch (const dvs::core::SensorFormatError&) {
  }
  try {
    dvs::core::SensorLogBuilder frames("fuzz");
    dvs::core::PhoneFramestampParser fp(frames, "fuzz", {});
    dvs::core::for_each_line_in(text, [&](std::string_view l, std::size_t) { fp.feed_line(l); });
  } catch (const dvs::core::SensorFormatError&) {
  }
  return 0;
}
