#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dvs::core {

// Times are int64 nanoseconds on one clock (the gyro's), everywhere in dvs.
using TimeNs = std::int64_t;

// Physical, right-handed body rate in rad/s in the camera frame (x right, y down, z forward):
// +y pans right. Every reader converts its device axes to this (gyro_integration.hpp).
struct GyroSample {
  TimeNs t_ns = 0;
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
};

// Lens shift of an OIS module, in pixels of the frame the intrinsics describe (x right, y down).
struct OisSample {
  TimeNs t_ns = 0;
  double ox = 0.0;
  double oy = 0.0;
};

// One video frame's timing. Row y of an H-row frame is read at t_start_ns + readout_ns * y / H.
// The readout is signed: a bottom-to-top sensor has readout_ns < 0 and t_start_ns at row 0, the
// last row it reads (so the same formula, the mesh and every lookup need no special case).
struct FrameTiming {
  TimeNs t_start_ns = 0;
  TimeNs exposure_ns = 0;
  TimeNs readout_ns = 0;
  TimeNs centre_ns() const { return t_start_ns + readout_ns / 2; }
};

// Pinhole intrinsics for a frame of width x height pixels.
struct Intrinsics {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  int width = 0;
  int height = 0;
  // The same camera for frames of w x h pixels (x scaled by w / width, y by h / height); itself
  // when it already describes w x h or when w or h is not positive.
  Intrinsics scaled_to(int w, int h) const;
};

// Everything a stabilizer needs to know about one recording, whatever file format it came from.
struct SensorLog {
  std::vector<GyroSample> gyro;     // strictly increasing t_ns
  std::vector<OisSample> ois;       // strictly increasing t_ns; empty when the camera has no OIS
  std::vector<FrameTiming> frames;  // strictly increasing t_start_ns
  std::optional<Intrinsics> intrinsics;
  std::string source;  // file or folder it was read from, for messages

  // The log for frames of w x h pixels: the intrinsics and the OIS offsets, which are pixels of
  // the frame the intrinsics describe, scaled together. Unchanged without intrinsics, when they
  // already describe w x h, or when w or h is not positive.
  SensorLog scaled_to(int w, int h) const&;
  SensorLog scaled_to(int w, int h) &&;
  // The sensor clock moved onto the frame clock: every gyro and OIS time plus ns (the frames are
  // on the frame clock already). Throws std::runtime_error, naming `source`, when a time would
  // leave int64 nanoseconds.
  SensorLog shifted_by(TimeNs ns) const&;
  SensorLog shifted_by(TimeNs ns) &&;
};

}  // namespace dvs::core
