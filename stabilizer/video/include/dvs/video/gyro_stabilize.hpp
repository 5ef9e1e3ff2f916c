#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/mesh/warp_mesh.hpp"
#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/core/smoothing/baselines.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/video/video_io.hpp"

namespace dvs::video {

// The gyro-only baselines of docs/architecture.md §8 on the project's own rotation pipeline (gyro
// integration, rolling-shutter warp mesh) and renderer.
enum class GyroBaseline {
  kNone,         // virtual = real pose at the frame centre: only the rolling shutter is corrected
  kExponential,  // causal exponential smoothing with look-ahead (classic EIS)
  kGaussian,     // offline Gaussian smoothing
};

// "none", "exponential" (or "eis"), "gaussian"; throws std::invalid_argument.
GyroBaseline parse_gyro_baseline(const std::string& name);
const char* to_string(GyroBaseline method);

struct GyroStabilizeOptions {
  GyroBaseline method = GyroBaseline::kGaussian;
  double zoom = 1.15;  // crop of the virtual camera (K_v = zoom * f)
  int mesh_rows = 12;
  int mesh_cols = 12;
  core::smoothing::ExponentialOptions exponential;
  core::smoothing::GaussianOptions gaussian;
  // Keep the virtual camera within the angle the crop margin allows (both baselines).
  bool limit_to_crop = true;
  // The camera's lens (scaled to the video); unset = the log's pinhole. See warp_mesh.hpp.
  std::optional<core::LensModel> lens;
  core::LensOutput lens_output = core::LensOutput::kPinhole;
  Codec codec = Codec::kMp4v;
  core::Overwrite overwrite = core::Overwrite::kYes;  // an existing output (VideoWriter's rules)
  long max_frames = 0;                                // 0 = all
  // A virtual path computed elsewhere (e.g. dvs_run's --path-csv), read at each frame centre;
  // it replaces `method`. The crop limit still applies when limit_to_crop is set.
  std::optional<core::smoothing::PosePath> given_path;
};

struct GyroStabilizeResult {
  core::smoothing::PosePath real_path;     // real orientation at each frame centre
  core::smoothing::PosePath virtual_path;  // virtual orientation at each frame centre
  long frames = 0;
  long mesh_not_converged = 0;  // vertices whose inverse did not converge, summed over frames
  double seconds = 0.0;         // smoothing + rendering + encoding, decoding included
};

// Virtual path (one pose per frame centre) of a baseline over a sensor log.
core::smoothing::PosePath baseline_virtual_path(const core::SensorLog& log,
                                                const GyroStabilizeOptions& options);

// Reads `input`, warps every frame from its real camera to the baseline's virtual camera and
// writes `output`. The log must hold the gyro, the frame timing (one entry per video frame) and
// the intrinsics (scaled to the video's size here when they differ).
GyroStabilizeResult stabilize_with_baseline(const std::filesystem::path& input,
                                            const core::SensorLog& log,
                                            const std::filesystem::path& output,
                                            const GyroStabilizeOptions& options = {});

}  // namespace dvs::video
