#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/sensors/reference_camera.hpp"

// dvs_eval's command line.
namespace dvs::eval_tool {

struct Args {
  // Metrics: --input, --stabilized; baselines (--stabilize): --input, --dataset, --output.
  std::string input, stabilized, output;
  std::string label, json, truth, path, plot, real, side_by_side;
  int width = 640;
  long max_frames = 0;  // 0: all
  std::optional<double> focal_px;
  bool image_motion = false;
  std::string stabilize, dataset, calibration, path_out, real_out, codec;
  double width_over_focal = core::kReferenceWidthOverFocal;
  std::optional<double> zoom;
  core::Overwrite overwrite = core::Overwrite::kRefuse;  // -y / -n, for every output
  std::vector<std::string> config_files;
};

// Fills `a` from the command line; the exit status when the program must stop (--help,
// --version: 0; a usage error: 2, printed).
std::optional<int> parse_args(int argc, char** argv, Args& a);

}  // namespace dvs::eval_tool
