#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dvs::video {

// Each frame's presentation time in nanoseconds relative to the first (earliest) frame, in
// presentation order, from the video stream's packet timestamps (demuxed only, nothing decoded).
// A variable frame rate is kept as it is stored. Packets the container marks as discarded (before
// an edit list's start) are left out, as a decoder leaves them out. Throws VideoError naming the
// file when it cannot be read or a packet has no timestamp at all.
// `end`, when given, receives how the demuxing ended, to tell a short (truncated) file from a
// whole one: the video packets found, discarded ones included, as the container's nb_frames
// counts them, and FFmpeg's text for the read that ended it.
struct DemuxEnd {
  long packets = 0;
  std::string reason;
};
std::vector<std::int64_t> read_frame_times_ns(const std::filesystem::path& video,
                                              DemuxEnd* end = nullptr);

}  // namespace dvs::video
