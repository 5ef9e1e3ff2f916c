#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dvs::core {

// Times are int64 nanoseconds on one clock (the gyro's), everywhere in dvs.
using TimeNs = std::int64_t;

// Angular rate in rad/s, already mapped into the image frame (x right, y down, z forward).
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

// One video frame's timing. Row y of an H-row frame is read at t_start_ns + readout_ns * y / H
// (for a bottom-to-top readout the reader flips rows so that this stays true of the image).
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
};

// Everything a stabilizer needs to know about one recording, whatever file format it came from.
struct SensorLog {
  std::vector<GyroSample> gyro;     // strictly increasing t_ns
  std::vector<OisSample> ois;       // strictly increasing t_ns; empty when the camera has no OIS
  std::vector<FrameTiming> frames;  // strictly increasing t_start_ns
  std::optional<Intrinsics> intrinsics;
  std::string source;  // file or folder it was read from, for messages
};

}  // namespace dvs::core
