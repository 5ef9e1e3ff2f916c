// Feeds arbitrary lines to the paper dataset's frame, gyro and OIS line parsers.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dvs/core/sensors/paper_dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string name = "fuzz";
  dvs::core::SensorLogBuilder builder(name);
  std::vector<dvs::core::PaperFrameRow> frames;
  const dvs::core::PaperDatasetOptions options;
  dvs::core::for_each_line_in(text, [&](std::string_view line, std::size_t n) {
    const dvs::core::LineRef at{&name, n};
    try {
      frames.push_back(dvs::core::parse_paper_frame_line(line, at));
    } catch (const dvs::core::SensorFormatError&) {
    }
    try {
      builder.add_gyro(dvs::core::parse_paper_gyro_line(line, at, options.axis_map), at);
    } catch (const dvs::core::SensorFormatError&) {
    }
    try {
      builder.add_ois(dvs::core::paper_ois_to_log(dvs::core::parse_paper_ois_line(line, at), frames,
                                                  options, at),
                      at);
    } catch (const dvs::core::SensorFormatError&) {
    }
  });
  return 0;
}
