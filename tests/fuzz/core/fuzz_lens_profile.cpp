// Feeds arbitrary bytes to the Gyroflow lens-profile reader (JSON).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "dvs/core/lens/lens_profile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const dvs::core::LensProfile p = dvs::core::parse_lens_profile(text, "fuzz.json");
    // What parses must survive its own writer, and give a lens that answers for its frame.
    const dvs::core::LensProfile again =
        dvs::core::parse_lens_profile(dvs::core::format_lens_profile(p), "again.json");
    const dvs::core::LensModel lens = again.lens();
    const auto px = lens.project({0.1, -0.05, 1.0});
    if (px) {
      lens.unproject(*px);
    }
    lens.unproject({0.0, 0.0});
  } catch (const dvs::core::LensProfileError&) {
  }
  return 0;
}
