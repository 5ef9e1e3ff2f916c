#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/video/video_probe.hpp"

namespace dvs_run {

// Where the sensor log comes from: given by a flag, or found beside the video.
struct SensorInputOptions {
  std::string csv;    // dvs plain sensor CSV (dvs-sensors,1)
  std::string gcsv;   // Gyroflow .gcsv (frames from the video's frame rate)
  std::string paper;  // folder in the paper's dataset layout
  std::string phone;  // folder in the phone-capture layout (gyro.txt + framestamp.txt)
  // Added to every gyro and OIS time: moves the sensor clock onto the frames' clock.
  dvs::core::TimeNs time_offset_ns = 0;
  std::optional<double> readout_ms;   // overrides the log's rolling-shutter readout
  std::optional<double> focal_px;     // for logs without intrinsics (gcsv): f in video pixels
  std::optional<std::string> orient;  // axis map override (e.g. "YXZ") for gcsv / phone
};

struct SensorInput {
  dvs::core::SensorLog log;
  std::string kind;  // "csv", "gcsv", "paper", "phone"
};

// Reads the log named by the options, or else the first of these beside the video:
//   <stem>.sensors.csv / <stem>.csv (dvs plain), <stem>.gcsv, a paper-layout folder (*frame*.txt
//   and *gyro*), a phone-capture folder (gyro.txt + framestamp.txt; the sync of
//   tests/data/phone/SYNC.md is applied: axis map YXZ, gyro +3.14 ms, readout 29.8 ms).
// Throws std::runtime_error saying what was looked for when nothing is found.
SensorInput load_sensor_input(const std::filesystem::path& video, const dvs::video::VideoInfo& info,
                              const SensorInputOptions& options);

}  // namespace dvs_run
