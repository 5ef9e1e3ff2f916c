#pragma once

// The reference implementation's camera (docs/architecture.md §4): 1920 x 1080 frames, focal
// length 1511.8 px, principal point at the centre. dvs's defaults where a log names no camera.

#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

inline constexpr Intrinsics kReferenceCamera{1511.8, 1511.8, 960.0, 540.0, 1920, 1080};

// W / f as the reference states it, rounded: 1.27 (the exact 1920 / 1511.8 is 1.270009). The
// synthetic renderer and the evaluation's defaults use this; a log without a focal length gets
// the exact ratio (RecordingHints::default_width_over_focal).
inline constexpr double kReferenceWidthOverFocal = 1.27;

}  // namespace dvs::core
