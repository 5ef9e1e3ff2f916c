#pragma once

#include "dvs/core/sensors/embedded_log.hpp"
#include "dvs/core/sensors/gpmf_telemetry.hpp"

namespace dvs::core {

// A GoPro file's telemetry as the log open_recording reads: gyro (rad/s) in its stored columns
// at the times of its fitted clock, accelerometer in g interpolated to the gyro's times and put
// in the gyro's columns, the camera model's axis map, the readout from SROT (the per-frame stream
// or the udta setting), exposures from SHUT, and the in-camera stabilization verdict. Throws
// (naming the file) when the gyro is malformed or its axes are unknown.
EmbeddedLog gpmf_embedded_log(const GpmfTelemetry& t);

// A MAX-style file with CORI and IORI: replaces e's gyro by the picture's own motion, one rate
// per frame from P_j = CORI_j x IORI_j on the frames' clock, readout 0 (the camera's warp
// corrected the shutter). Checked first: CORI's rates must follow the gyro's
// columns (correlation >= 0.9 per axis at the best lag within +-100 ms). gpmf_embedded_log calls
// it for every file whose IORI turns; why_not says why it did not apply.
struct GpmfUndo {
  bool done = false;
  std::string why_not;
  double lag_ms = 0.0;  // CORI's frames on the gyro's clock: gyro time = frame time + lag
  Eigen::Vector3d correlation = Eigen::Vector3d::Zero();
};
GpmfUndo undo_in_camera_stabilization(const GpmfTelemetry& t, EmbeddedLog& e);

}  // namespace dvs::core
