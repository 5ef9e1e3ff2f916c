// Feeds arbitrary bytes to the GPMF KLV parser as one gpmd payload, and the streams it accepts to
// the telemetry reader (sample clock, axis map, stabilization verdict, the log).
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "dvs/core/sensors/gpmf.hpp"
#include "dvs/core/sensors/gpmf_log.hpp"
#include "dvs/core/sensors/gpmf_telemetry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    dvs::core::parse_gpmf_payload(data, size, {"fuzz.gpmf", 0});
    // The same bytes as two payloads of a file, 1 s each, through everything that follows.
    std::vector<dvs::core::GpmfPacket> packets(2);
    for (std::size_t k = 0; k < 2; ++k) {
      packets[k].bytes.assign(data, data + size);
      packets[k].start_ns = static_cast<std::int64_t>(k) * 1'000'000'000;
      packets[k].duration_ns = 1'000'000'000;
    }
    const dvs::core::GpmfTelemetry t = dvs::core::read_gpmf_telemetry(packets, {}, "fuzz.mp4");
    dvs::core::gpmf_embedded_log(t);
  } catch (const std::runtime_error&) {
    // GpmfFormatError and the telemetry's refusals (no gyro, unknown axes) are the expected
    // outcomes.
  }
  return 0;
}
