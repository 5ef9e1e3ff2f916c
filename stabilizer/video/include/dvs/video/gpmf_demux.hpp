#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dvs/core/sensors/gpmf_telemetry.hpp"

namespace dvs::video {

// A GoPro MP4's telemetry as the container holds it: the packets of its `gpmd` data track with
// their spans on the presentation timeline, in ns from the video's first frame (the clock
// read_frame_times_ns gives the frames), and the `moov/udta/GPMF` box of global settings.
struct GpmfTrack {
  std::vector<core::GpmfPacket> packets;
  std::vector<std::uint8_t> udta_gpmf;  // empty when the file has none (HERO5)
  std::string firmware;                 // the container's "firmware" tag ("HD5.02.02.00.00")
};

// nullopt when the file has no gpmd track (or is no video libavformat opens); throws VideoError
// naming the file on a read error or a gpmd packet without a timestamp or duration.
std::optional<GpmfTrack> demux_gpmf(const std::filesystem::path& video);

// The file's GPMF telemetry: demux_gpmf + core::read_gpmf_telemetry; nullopt without a gpmd track.
std::optional<core::GpmfTelemetry> read_gpmf_file(const std::filesystem::path& video);

}  // namespace dvs::video
