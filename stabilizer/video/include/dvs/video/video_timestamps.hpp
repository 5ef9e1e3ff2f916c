#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace dvs::video {

// Each frame's presentation time in nanoseconds relative to the first (earliest) frame, in
// presentation order, from the video stream's packet timestamps (demuxed only, nothing decoded).
// A variable frame rate is kept as it is stored. Packets the container marks as discarded (before
// an edit list's start) are left out, as a decoder leaves them out. Throws VideoError naming the
// file when it cannot be read or a packet has no timestamp at all.
std::vector<std::int64_t> read_frame_times_ns(const std::filesystem::path& video);

}  // namespace dvs::video
