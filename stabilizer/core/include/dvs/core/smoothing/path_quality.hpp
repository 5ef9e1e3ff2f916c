#pragma once

#include <vector>

#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/core/smoothing/pose_path.hpp"

// Noise-free quality measures of a stabilized camera path, computed from the poses alone (no
// feature matching): how much high-frequency rotation the virtual camera still has, and how much
// crop the path needs to stay inside the real frames. They let methods be compared at equal crop.
namespace dvs::core::smoothing {

struct JitterOptions {
  // The slow part of the frame-to-frame rotation is intended camera motion; what a Gaussian
  // low-pass of this sigma does not explain is shake the viewer sees.
  double lowpass_sigma_s = 0.25;
  // Frames this close to either end are not scored: the low-pass has no data on one side there.
  double edge_s = 0.5;
};

struct PathJitter {
  long frames = 0;            // frame pairs scored
  double rms_deg = 0.0;       // RMS over pairs of |high-frequency frame-to-frame rotation|
  double roll_rms_deg = 0.0;  // its component about the optical axis
  // The same motion as image displacement at the frame's centre and four corners (input pixels,
  // pinhole at `camera`), RMS over pairs and points: what the rotation moves on screen.
  double rms_px = 0.0;
  double max_px = 0.0;
};

// High-frequency residual of the path's frame-to-frame rotation ω_k = log(q_k ⊗ q_{k−1}*):
// ω − G_σ * ω per axis (Gaussian in time, normalised over the frames that exist).
// Throws std::invalid_argument for fewer than 3 poses or a camera without a focal length.
PathJitter high_frequency_jitter(const PosePath& path, const Intrinsics& camera,
                                 const JitterOptions& options = {});

struct CropNeed {
  double max_zoom = 1.0;           // the smallest crop factor that contains the path at every frame
  double p99_zoom = 1.0;           // the 99th percentile over frames
  double fov_kept = 1.0;           // 1 / max_zoom: the linear share of the frame the output keeps
  double max_deviation_deg = 0.0;  // largest angle between virtual and real camera
};

// The crop each frame needs: the smallest zoom z (>= 1) for which every point of the output
// window's border (pinhole z·f, centred, sampled along the edges) seen through the virtual pose
// lands inside the real camera's frame (pinhole, whole frame at the frame centre's pose; the
// rolling shutter is ignored). `real` and `virt` are one pose per frame, in step. Frames that no
// zoom up to `zoom_limit` contains count as zoom_limit.
CropNeed crop_needed(const std::vector<Quat>& real, const std::vector<Quat>& virt,
                     const Intrinsics& camera, double zoom_limit = 4.0);

// How far a path's frame-to-frame rotation strays from a true intended path's: the RMS over frame
// pairs of the angle between q_k ⊗ q_{k−1}* and t_k ⊗ t_{k−1}*, in degrees per frame. One pose
// per frame in each, in step; throws std::invalid_argument for fewer than 2 or unequal sizes.
double step_residual_rms_deg(const std::vector<Quat>& path, const std::vector<Quat>& truth);

// The zoom one frame needs (see crop_needed).
double frame_crop_needed(const Quat& real, const Quat& virt, const Intrinsics& camera,
                         double zoom_limit = 4.0);

}  // namespace dvs::core::smoothing
