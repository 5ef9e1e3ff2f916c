#pragma once

#include "dvs/core/recording/embedded_log.hpp"
#include "dvs/core/sensors/gpmf_telemetry.hpp"

namespace dvs::core {

// A GoPro file's telemetry as the log open_recording reads: gyro (rad/s) in its stored columns
// at the times of its fitted clock, accelerometer in g interpolated to the gyro's times and put
// in the gyro's columns, the camera model's axis map, the readout from SROT (the per-frame stream
// or the udta setting), exposures from SHUT, and the in-camera stabilization verdict. Throws
// (naming the file) when the gyro is malformed or its axes are unknown.
EmbeddedLog gpmf_embedded_log(const GpmfTelemetry& t);

}  // namespace dvs::core
