#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/recording/recording.hpp"

// dvs_run's command line.
namespace dvs::run_tool {

struct Args {
  std::string input, output, predictor, weights, codec = "h264", flow_preset = "ultrafast";
  std::string path_csv, side_by_side, plot;
  std::string preset, pix_fmt;
  std::string lens, lens_output = "pinhole";
  std::optional<std::string> horizon_lock;  // --horizon-lock's DEG ("" = level)
  int crf = -1;
  long long bitrate = 0;
  core::Overwrite overwrite = core::Overwrite::kRefuse;
  core::RecordingHints hints;
  std::vector<std::string> config_files;  // --config FILE: inputs too
  bool allow_partial = false, sensor_only = false, fixed = false, profile = false, quiet = false;
  bool crop_limit = true;
  bool auto_sync = false;
  double zoom = 1.15;
  std::optional<double> fov_deg;
  std::optional<double> soft_threshold;
  std::optional<int> warmup_steps;  // --model-warmup; unset: the predictor's default
  double eis_tau_ms = 400.0, eis_lookahead_ms = 400.0;              // --predictor exponential
  double gaussian_sigma_ms = 300.0, gaussian_lookahead_ms = 400.0;  // --predictor gaussian
  int mesh_rows = 12, mesh_cols = 12, threads = -1, flow_width = 480;
  long max_frames = -1;
};

// Fills `a` from the command line; the exit status when the program must stop (--help,
// --version: 0; a usage error: 2, printed).
std::optional<int> parse_args(int argc, char** argv, Args& a);

}  // namespace dvs::run_tool
