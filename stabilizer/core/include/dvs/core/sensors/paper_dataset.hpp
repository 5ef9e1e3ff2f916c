#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/sensors/reference_camera.hpp"
#include "dvs/core/sensors/sensor_log_builder.hpp"

namespace dvs::core {

// The paper's dataset: one folder per video holding
//   *frame*.txt  7 columns: frame time ns, exposure ns, lens position, readout ns,
//                frame time in the OIS clock ns, zoom, frame id
//   *gyro*       6 columns: t us, wx, wy, wz (rad/s), another time (ignored), frame id
//   *ois*.txt    4 columns: frame id, ox, oy (px of the 4032-wide active array), t ns (OIS clock)
//   flo/, flo_back/  optional Middlebury flows (see flo.hpp)
// Fields are separated by commas or blanks. Frame start = frame time - exposure/2. OIS times move
// to the gyro clock by the offset (frame time - frame time in OIS clock) of the OIS row's frame
// id (or of the nearest frame when the id is unknown); OIS offsets are scaled by
// frame width / active_array_width.
struct PaperDatasetOptions {
  // Physical camera-frame rates from the Pixel 4's device axes: camera = (-wy, -wx, -wz), a proper
  // rotation. (The reference swaps to (wy, wx, wz) and integrates with the opposite sign, which
  // is the same motion.)
  Eigen::Matrix3d axis_map = (Eigen::Matrix3d() << 0, -1, 0, -1, 0, 0, 0, 0, -1).finished();
  double active_array_width = 4032.0;
  Intrinsics intrinsics = kReferenceCamera;
  SensorLimits limits;
};

struct PaperFrameRow {
  TimeNs t_ns = 0;
  TimeNs exposure_ns = 0;
  double lens_position = 0.0;
  TimeNs readout_ns = 0;
  TimeNs t_ois_clock_ns = 0;
  double zoom = 1.0;
  std::int64_t frame_id = 0;
};

struct PaperDataset {
  SensorLog log;
  std::vector<PaperFrameRow> frame_rows;   // as read, before the exposure shift
  std::string video_path;                  // the folder's .mp4, empty when there is none
  std::vector<std::string> flow_forward;   // sorted flo/*.flo
  std::vector<std::string> flow_backward;  // sorted flo_back/*.flo
  std::vector<std::string> files_read;     // the frame, gyro and OIS logs
};

// Line parsers (live feeds share them). The gyro parser needs no other file; OIS rows need the
// frame rows already read, to reach the gyro clock.
PaperFrameRow parse_paper_frame_line(std::string_view line, const LineRef& at);
GyroSample parse_paper_gyro_line(std::string_view line, const LineRef& at,
                                 const Eigen::Matrix3d& axis_map);
struct PaperOisRow {
  std::int64_t frame_id = 0;
  double ox = 0.0, oy = 0.0;
  TimeNs t_ois_clock_ns = 0;
};
PaperOisRow parse_paper_ois_line(std::string_view line, const LineRef& at);
// Moves an OIS row to the gyro clock and the frame's pixel size.
// Throws SensorFormatError at `at` when the clock shift overflows int64.
OisSample paper_ois_to_log(const PaperOisRow& row, const std::vector<PaperFrameRow>& frames,
                           const PaperDatasetOptions& options, const LineRef& at);

// The folder's video (its one .mp4), empty when there is none; throws SensorFormatError when
// there are several.
std::string paper_dataset_video(const std::string& folder);

// Reads a folder. Throws SensorFormatError when a required file is missing or ambiguous.
PaperDataset read_paper_dataset(const std::string& folder, const PaperDatasetOptions& options = {},
                                SensorWarnings* warnings = nullptr);

struct PaperWriteOptions {
  Eigen::Matrix3d axis_map = PaperDatasetOptions{}.axis_map;  // inverted on writing
  double active_array_width = 4032.0;
  int frame_width = kReferenceCamera.width;
  // OIS clock = gyro clock - this; frame time in the OIS clock is derived with it.
  TimeNs ois_clock_offset_ns = 0;
  std::string prefix = "";  // files are <prefix>frame.txt, <prefix>gyro.txt, <prefix>ois.txt
  Overwrite overwrite = Overwrite::kYes;  // each file through dvs/core/io/output_file.hpp
};
// Writes frame, gyro and OIS files (OIS file only when log.ois is not empty) into `folder`
// (created if needed). Frame time written = t_start + exposure/2; gyro times are written in us
// with 3 decimals, so ns survive the round trip.
void write_paper_dataset(const std::string& folder, const SensorLog& log,
                         const PaperWriteOptions& options = {});

}  // namespace dvs::core
