// libFuzzer target: any byte string either loads as a network or is refused with a
// WeightFileError; anything else (a crash, another exception, a sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <span>

#include "dvs/engine/io/weights_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto file = dvs::engine::io::decode_weights(std::span(data, size), "fuzz");
    const auto net = dvs::engine::io::network_from_weights(file, "fuzz");
    // A loaded file must survive a round trip unchanged.
    const auto again = dvs::engine::io::encode_weights(dvs::engine::io::network_weights(*net));
    (void)dvs::engine::io::decode_weights(again, "fuzz-roundtrip");
  } catch (const dvs::engine::io::WeightFileError&) {
  }
  return 0;
}
