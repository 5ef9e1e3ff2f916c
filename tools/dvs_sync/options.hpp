#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"

// dvs_sync's command line.
namespace dvs::sync_tool {

struct Args {
  std::string input, sensors, matches_in, matches_out, axes = "proper", calibration_out, lens;
  bool write_calibration = false, fixed_readout = false, estimate_focal = false;
  core::Overwrite overwrite = core::Overwrite::kRefuse;  // -y / -n, for every output
  std::vector<std::string> config_files;
  long first = 0, last = -1;
  int shift_lo = -2, shift_hi = 2;
  double range_ms = 200, step_ms = 1, trim = 0.9, huber = 2;
  std::optional<double> readout_ms, focal_px, fov_deg;
  int max_corners = 300;
};

// Fills `a` from the command line; the exit status when the program must stop (--help,
// --version: 0; a usage error: 2, printed).
std::optional<int> parse_args(int argc, char** argv, Args& a);

}  // namespace dvs::sync_tool
