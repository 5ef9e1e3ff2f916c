#include "dvs/core/online/frame_coverage.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace dvs::core::online {

namespace {

std::string ms(TimeNs ns) {
  char b[64];
  std::snprintf(b, sizeof b, "%.1f ms", static_cast<double>(ns) / 1e6);
  return b;
}

// "frame 7" or "frames 3..7".
std::string frames_named(std::size_t from, std::size_t to) {
  return from == to ? "frame " + std::to_string(from)
                    : "frames " + std::to_string(from) + ".." + std::to_string(to);
}

TimeNs readout_begin(const FrameTiming& f) {
  return f.t_start_ns + std::min<TimeNs>(0, f.readout_ns);
}
TimeNs readout_end(const FrameTiming& f) {
  return f.t_start_ns + std::max<TimeNs>(0, f.readout_ns);
}

}  // namespace

FrameCoverage frame_coverage(std::span<const FrameTiming> frames, std::span<const GyroSample> gyro,
                             TimeNs lookahead_ns) {
  if (gyro.empty()) {
    throw std::invalid_argument("frame_coverage: no gyro samples");
  }
  FrameCoverage c;
  c.frames = frames.size();
  c.gyro_first_ns = gyro.front().t_ns;
  c.gyro_last_ns = gyro.back().t_ns;
  c.lookahead_ns = lookahead_ns;
  if (frames.empty()) {
    return c;
  }
  // A frame stands for its slot: its readout and half the interval to the nearest frame on
  // either side. A camera's log may start a little after its first frame (a GoPro's first GPMF
  // payload 11 ms after it): that frame is still stabilized, its rows before the log holding the
  // first pose, as the lookups do at the ends.
  const auto reached = [&](std::size_t k) {
    TimeNs half = 0;
    if (k > 0) {
      half = (frames[k].t_start_ns - frames[k - 1].t_start_ns) / 2;
    }
    if (k + 1 < frames.size()) {
      const TimeNs next = (frames[k + 1].t_start_ns - frames[k].t_start_ns) / 2;
      half = k > 0 ? std::min(half, next) : next;
    }
    return readout_end(frames[k]) + half >= c.gyro_first_ns &&
           readout_begin(frames[k]) - half <= c.gyro_last_ns;
  };
  while (c.first < frames.size() && !reached(c.first)) {
    ++c.first;
  }
  c.end = frames.size();
  while (c.end > c.first && !reached(c.end - 1)) {
    --c.end;
  }
  if (c.first == c.end) {
    c.first = c.end = 0;
  }
  c.missing_before_ns = std::max<TimeNs>(0, c.gyro_first_ns - readout_begin(frames.front()));
  c.missing_after_ns = std::max<TimeNs>(0, readout_end(frames.back()) - c.gyro_last_ns);
  for (std::size_t k = c.first; k < c.end; ++k) {
    if (frames[k].centre_ns() + lookahead_ns > c.gyro_last_ns) {
      ++c.shrunk_lookahead;
    }
  }
  if (!c.none()) {
    c.lookahead_short_ns =
        std::max<TimeNs>(0, frames[c.end - 1].centre_ns() + lookahead_ns - c.gyro_last_ns);
  }
  return c;
}

std::string FrameCoverage::describe() const {
  if (complete()) {
    return "";
  }
  const std::string gyro = "the gyro (" + ms(gyro_first_ns) + " .. " + ms(gyro_last_ns) + ")";
  if (none()) {
    return gyro + " reaches none of the " + std::to_string(frames) + " frames";
  }
  std::string text = gyro + " does not reach ";
  std::string why;
  if (first > 0) {
    text += frames_named(0, first - 1);
    why = "it starts " + ms(missing_before_ns) + " after the first frame's first row";
  }
  if (end < frames) {
    text += first > 0 ? " and " : "";
    text += frames_named(end, frames - 1);
    why += (why.empty() ? "it ends " : ", ends ") + ms(missing_after_ns) +
           " before the last frame's last row";
  }
  return text + " of the " + std::to_string(frames) + " (" + why + "); it covers " +
         frames_named(first, end - 1);
}

std::string FrameCoverage::describe_lookahead() const {
  if (shrunk_lookahead == 0) {
    return "";
  }
  return "the gyro ends " + ms(lookahead_short_ns) + " before the last frame's centre + " +
         ms(lookahead_ns) + " of look-ahead: the look-ahead shrinks to the log over the last " +
         std::to_string(shrunk_lookahead) + (shrunk_lookahead == 1 ? " frame" : " frames");
}

}  // namespace dvs::core::online
