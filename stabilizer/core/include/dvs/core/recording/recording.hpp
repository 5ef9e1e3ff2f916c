#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dvs/core/recording/calibration.hpp"
#include "dvs/core/sensors/embedded_log.hpp"
#include "dvs/core/sensors/reference_camera.hpp"
#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/core/sensors/sensor_log_builder.hpp"

namespace dvs::core {

// One recording, whatever it was logged with: the single place where formats are detected,
// calibrations applied and intrinsics decided, so that every tool reads a capture the same way.
// kEmbedded: the log is inside the video file (read by one of RecordingHints::embedded_readers).
enum class RecordingFormat { kAuto, kPlainCsv, kGcsv, kPaperDataset, kPhoneCapture, kEmbedded };
// "dvs-sensors csv", "gcsv", "paper", "phone", "embedded"
const char* format_name(RecordingFormat f);

struct RecordingHints {
  RecordingFormat format = RecordingFormat::kAuto;
  // The sensor log (file or folder) when it is not the `path` itself or found beside it.
  std::string sensors;
  // The video's own frame times (ns from its first frame, from the stream's timestamps) and its
  // size. Logs without frame timing (.gcsv) take their frames from these; every log's intrinsics
  // are scaled to this size.
  std::vector<TimeNs> video_frame_times_ns;
  int video_width = 0;
  int video_height = 0;
  // Overrides, strongest first over the calibration file and the log.
  std::optional<double> focal_px;           // in video pixels
  std::optional<double> fov_deg;            // horizontal field of view; gives the focal length
  std::optional<Eigen::Matrix3d> axis_map;  // camera = M · file axes
  std::optional<TimeNs> time_offset_ns;     // added to every sensor time
  std::optional<TimeNs> readout_ns;
  // A calibration file; empty: the first of calibration_candidates() that exists, unless
  // find_calibration is false.
  std::string calibration;
  bool find_calibration = true;
  // When neither log, calibration nor option gives a focal length: f = width / this (the
  // reference's 1920 / 1511.8).
  double default_width_over_focal = kReferenceCamera.width / kReferenceCamera.fx;
  // Gaps are warnings by default: real logs have holes (the phone capture: 235 ms), and the
  // stabilizer interpolates across them and reports frames it could not cover.
  SensorLimits limits = [] {
    SensorLimits l;
    l.gap_policy = GapPolicy::kWarn;
    return l;
  }();
  // Readers of logs stored inside a video (GoPro GPMF, ...), tried in order when no log is found
  // beside it. dvs_core has none of its own (it links no demuxer);
  // dvs::video::open_video_recording fills in the video library's (embedded_log.hpp).
  EmbeddedLogReaders embedded_readers;
  InCameraStabilization in_camera_stabilization = InCameraStabilization::kRefuse;
};

struct Recording {
  // Physical camera-frame rates, one FrameTiming per frame to stabilize, intrinsics always set
  // (for the video's size when it was given).
  SensorLog log;
  RecordingFormat format = RecordingFormat::kAuto;
  std::string sensor_path;  // the file or folder the log came from
  // The recording's frames: a video file, or (phone capture) image files, one per log.frames.
  std::string video_path;
  std::vector<std::string> frame_images;
  // Image sequences: each image's file number, and the whole frame log they were picked from
  // (file N is frame_table[N + frame_index_offset]), so a time sync can test other pairings.
  std::vector<long> frame_numbers;
  std::vector<FrameTiming> frame_table;
  std::string calibration_path;  // empty when none was applied
  std::optional<Calibration> calibration;
  std::string axis_source;        // "format", "calibration", "option", "file orientation XYZ"
  std::string intrinsics_source;  // "log", "calibration", "--focal", "--fov-deg", "default"
  std::map<std::string, std::string> metadata;  // format keys kept as written (gcsv: all others)
  std::string lens_profile;                     // gcsv lensprofile / lens_info, when present
  std::string lens_hint;  // what an embedded log says of the lens (GoPro: fisheye wide modes)
  // The camera stabilized the picture itself (read under InCameraStabilization::kAccept).
  bool in_camera_stabilized = false;
  std::string in_camera_evidence;
  std::vector<Eigen::Vector3d> accel;  // camera frame, one per gyro sample, or empty
  std::vector<std::string> flow_forward, flow_backward;  // paper layout's precomputed flows
  std::vector<std::string> warnings;
  // Every file the loader read (the log's files, the calibration, the video it found): outputs
  // are checked against them (dvs/core/io/output_file.hpp's check_distinct_files).
  std::vector<std::string> files_read;
};

// `path` is a video, a sensor log (.gcsv, dvs-sensors csv), or a folder (paper layout, phone
// capture). For a video the log is looked for beside it: STEM.sensors.csv, STEM.csv (dvs-sensors),
// STEM.gcsv, a paper-layout folder, a phone capture; then inside it (hints.embedded_readers).
// Throws std::runtime_error (or SensorFormatError) with the file and what was looked for or
// expected; when no log is found at all, the message names the ways to get one.
Recording open_recording(const std::string& path, const RecordingHints& hints = {});

// Where a calibration for `path` is looked for: STEM.calib.txt beside a file, and
// dvs.calib.txt inside a folder (or beside the video's folder's log).
std::vector<std::string> calibration_candidates(const std::string& path);

// The format of a sensor file or folder from its content (magic line, the files a folder holds);
// kAuto when `path` is none of them (a video, say).
RecordingFormat detect_format(const std::string& path);

// The video beside a sensor file: STEM.mp4, .mov, .mkv, .avi (either case); empty when none.
std::string video_beside(const std::string& sensor_file);

}  // namespace dvs::core
