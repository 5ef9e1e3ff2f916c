#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/video/synth/synth_clip.hpp"

// dvs_synth's command line.
namespace dvs::synth_tool {

struct Args {
  video::synth::SynthOptions synth;
  std::string out_dir, name, scene_path, codec = "mp4v", gyro_log, gyro_calibration,
                                         near_scene_path, lens_path;
  double intended_sigma = 0.5;
  core::Overwrite overwrite = core::Overwrite::kRefuse;  // -y / -n, for the clip's files
  std::vector<std::string> config_files;
};

// Fills `a` from the command line; the exit status when the program must stop (--help,
// --version: 0; a usage error: 2, printed).
std::optional<int> parse_args(int argc, char** argv, Args& a);

}  // namespace dvs::synth_tool
