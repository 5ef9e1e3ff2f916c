#pragma once

#include <optional>
#include <string>

#include "dvs/video/image_motion.hpp"

#include "dvs/video/path_metrics.hpp"
#include "dvs/video/video_metrics.hpp"

namespace dvs::tools {

// What one evaluation produced, for the table and the JSON file.
struct Report {
  std::string label;
  std::string input;
  std::string output;
  video::EvalResult metrics;
  std::optional<video::PathResidual> residual;
  std::optional<video::StabilityScore> path_stability;  // of --path's ideal views
  std::optional<video::ImageMotion> image_motion_input, image_motion_output;
};

// One line per metric, human-readable.
std::string format_table(const Report& r);
// The whole report as JSON (per-frame values included).
std::string format_json(const Report& r);

}  // namespace dvs::tools
