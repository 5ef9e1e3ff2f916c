#pragma once

#include <cstdint>
#include <limits>

#include "dvs/core/quaternion.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

// An orientation at a time: R(q) maps world to camera coordinates at t_ns.
struct TimedQuat {
  TimeNs t_ns = 0;
  Quat q;
};

// How a lookup by time was answered. Lookups never invent identity outside the data: a time
// before the first or after the last sample is clamped to that sample, and says so.
enum class LookupStatus : std::uint8_t {
  kInside,         // t within [first, last]: interpolated (or exact at a sample)
  kClampedBefore,  // t before the first sample: the first sample's value
  kClampedAfter,   // t after the last sample: the last sample's value
  kEmpty,          // no data at all: the value is meaningless (identity / zero)
};

const char* to_string(LookupStatus status);

struct PoseLookup {
  Quat q;
  LookupStatus status = LookupStatus::kEmpty;
  bool inside() const { return status == LookupStatus::kInside; }
};

enum class InterpolationMethod : std::uint8_t { kSlerp, kNlerp };

// The times a source has real data for: its lookups inside are measured, outside they hold the
// nearest end's pose. An unbounded end means the source does not say (a live stream going on).
struct DataSpan {
  TimeNs first = std::numeric_limits<TimeNs>::min();
  TimeNs last = std::numeric_limits<TimeNs>::max();
};

// Anything that answers "what was the orientation at time t": the offline track of a whole
// log, the bounded online queue, the queue of virtual poses.
class PoseSource {
 public:
  virtual ~PoseSource() = default;
  virtual PoseLookup at(TimeNs t) const = 0;
  // Where the data begins and ends, for the readers that shrink a window at an end of the log
  // rather than read held poses as if the camera had stopped (smoothing::gaussian_smoothed).
  // The online stabilizer says so (OnlineStabilizer: the first gyro sample, and the last once
  // the sensors have ended); other sources say nothing.
  virtual DataSpan span() const { return {}; }
};

}  // namespace dvs::core
