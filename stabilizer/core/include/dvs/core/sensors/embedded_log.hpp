#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

// A gyro log stored inside the video file itself (GoPro's GPMF gpmd track; Sony's rtmd, DJI's and
// Insta360's telemetry would be the next), as one reader found it.
struct EmbeddedLog {
  std::string format;  // "GoPro GPMF", for messages and Recording::metadata["format"]
  // Gyro in the file's stored columns (open_recording applies camera_from_file, or the
  // calibration's / --orientation's map instead), times in ns from the video's first frame. No
  // frames: they come from the video's own timestamps, as for a .gcsv.
  SensorLog log;
  std::vector<Eigen::Vector3d> accel;  // g, the gyro's stored columns, one per gyro sample
  Eigen::Matrix3d camera_from_file = Eigen::Matrix3d::Identity();
  std::string axis_source;                      // how the reader knows the map
  std::optional<TimeNs> readout_ns;             // top to bottom, when the file says
  std::vector<TimeNs> exposure_ns;              // per video frame, when the file says
  std::map<std::string, std::string> metadata;  // camera model, firmware, rates fitted, ...
  std::string lens_hint;  // what the camera says of its lens ("GoPro wide (VFOV W): fisheye")
  std::vector<std::string> warnings;
  // The camera stabilized the picture itself: its raw gyro then over-corrects. `how_to_avoid`
  // says what to turn off in the camera.
  bool in_camera_stabilized = false;
  std::string in_camera_evidence;
  std::string how_to_avoid;
};

// One container format's reader. The registry is a plain list handed to open_recording
// (RecordingHints::embedded_readers) rather than a global table: no global mutable state, and
// dvs_core never links a demuxer (it builds for bare boards without libav), so the readers that
// need one live in the video library, which fills the list (dvs/video/embedded_readers.hpp).
// Adding a camera family is one file: a class like this and a line in that list.
class EmbeddedLogReader {
 public:
  virtual ~EmbeddedLogReader() = default;
  virtual std::string name() const = 0;  // "GoPro GPMF (gpmd track)"
  // nullopt when the video holds none of this reader's telemetry; throws (naming the file) when
  // it holds a malformed one.
  virtual std::optional<EmbeddedLog> read(const std::string& video) const = 0;
};
using EmbeddedLogReaders = std::vector<std::shared_ptr<const EmbeddedLogReader>>;

// What to do with a file the camera already stabilized.
enum class InCameraStabilization {
  kRefuse,  // the default: a clear error that says what to turn off
  kAccept,  // read it anyway (dvs_sync measuring it; a user who wants a second pass)
};

}  // namespace dvs::core
