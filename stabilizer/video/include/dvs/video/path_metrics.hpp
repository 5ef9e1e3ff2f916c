#pragma once

#include "dvs/core/sensors/reference_camera.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/video/homography_metrics.hpp"

namespace dvs::video {

struct PathResidualOptions {
  double focal_px = core::kReferenceCamera.fx;  // converts angles to pixels at the image centre
  // The residual's slow part (a centred moving average over this window) is a choice of the
  // stabilizer (how closely to follow); what is left after removing it is the shake it let through.
  core::TimeNs highpass_window_ns = 1'000'000'000;
};

struct PathResidual {
  long frames = 0;
  double rms_deg = 0.0;  // whole residual rotation, after removing its mean
  double max_deg = 0.0;
  double hf_rms_deg = 0.0;  // high-frequency residual rotation
  double hf_max_deg = 0.0;
  double hf_rms_px = 0.0;  // the same in pixels at focal_px
};

// Residual rotation of a camera path (one pose per output frame) against the true intended path
// (world->camera, interpolated at each pose's time): e_k = log(V_k ⊗ T(t_k)*).
PathResidual path_residual(const core::smoothing::PosePath& camera,
                           const core::smoothing::PosePath& truth,
                           const PathResidualOptions& options = {});

// The stability score (docs/architecture.md §7) of a camera path's ideal output: the homographies
// between the pinhole views of consecutive poses (focal_px, principal point at the centre of a
// width × height frame), chained exactly as the measured ones are. It has no feature-matching
// error, so where the measured score differs much from it, the estimator's error is of the order of
// the motion.
StabilityScore path_stability(const core::smoothing::PosePath& camera, double focal_px,
                              double width, double height);

}  // namespace dvs::video
