#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "dvs/core/sensors/sensor_log.hpp"

// Which frames of a recording its gyro log covers, for the front ends that stabilize a whole
// recording (dvs_run). The online stabilizer shrinks the look-ahead and the history at either
// end of the log (online_stabilizer.hpp), so a frame needs only the gyro over its own time: only
// frames that lie wholly outside the log are left out.
namespace dvs::core::online {

struct FrameCoverage {
  std::size_t frames = 0;  // frames the log times
  std::size_t first = 0;   // the first frame whose readout the gyro reaches
  std::size_t end = 0;     // one past the last such frame; first == end: none
  TimeNs gyro_first_ns = 0;
  TimeNs gyro_last_ns = 0;
  TimeNs lookahead_ns = 0;
  // Covered frames whose centre + look-ahead lies past the last gyro sample (their look-ahead
  // shrinks), and by how much the last covered frame's falls short.
  std::size_t shrunk_lookahead = 0;
  TimeNs lookahead_short_ns = 0;
  // How far the gyro starts after the first frame's first row and ends before the last frame's
  // last row (0 when it reaches them).
  TimeNs missing_before_ns = 0;
  TimeNs missing_after_ns = 0;

  bool complete() const { return first == 0 && end == frames; }
  bool none() const { return first >= end; }
  // What is not covered, exactly ("" when complete()), e.g. "the gyro (0.0 ms .. 2950.0 ms) does
  // not reach frame 89 of the 90 (it ends 16.7 ms before its last row); it covers frames 0..88".
  std::string describe() const;
  // The frames whose look-ahead shrinks ("" when none).
  std::string describe_lookahead() const;
};

// `gyro` non-empty and in increasing time, `frames` in increasing start time. A frame is
// covered when any part of its slot, the readout [t_start, t_start + readout] (either direction)
// widened by half the interval to the nearest frame, lies within [first, last] gyro sample.
FrameCoverage frame_coverage(std::span<const FrameTiming> frames, std::span<const GyroSample> gyro,
                             TimeNs lookahead_ns);

}  // namespace dvs::core::online
