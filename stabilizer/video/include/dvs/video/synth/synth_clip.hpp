#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/video/synth/motion_profile.hpp"

namespace dvs::video::synth {

struct SynthOptions {
  std::string profile = "walking";
  std::uint64_t seed = 1;
  int width = 1920;
  int height = 1080;
  double fps = 30.0;
  double duration_s = 10.0;
  double width_over_focal = 1.27;  // W / f, the reference camera's
  double readout_ms = 25.0;        // rolling-shutter readout, top to bottom; 0 = global shutter
  double exposure_ms = 10.0;       // logged only (no motion blur is rendered)
  double gyro_hz = 400.0;
  double gyro_noise_rad_s = 0.003;  // white noise, standard deviation per sample and axis
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  bool ois = false;
  double ois_gain = 0.7;    // fraction of the shake's image motion the lens cancels
  double ois_max_px = 0.0;  // lens travel limit, pixels of the frame; 0 = 2% of the width
  double ois_hz = 200.0;
  // The photograph spans this many times the output's horizontal field of view; outside it the
  // scene repeats mirrored, so that the warp never shows an empty border.
  double scene_fov_scale = 1.0;
  core::TimeNs first_frame_ns = 1'000'000'000;  // gyro clock of the first frame's first row
  double sensor_margin_s = 1.0;                 // gyro / OIS logged this long before and after
};

// A synthetic shaky clip with exact ground truth. The scene is a photograph on the plane at
// infinity seen by a reference camera at the world origin (so every frame is a rotation
// homography of it); the camera orientation is exp(shake) ⊗ intended from a CameraMotion; each
// row y of frame k is rendered with the true orientation and lens offset at its own read time
// t0_k + readout * y / H, through p = K(o(t)) R(t) d. The world frame is chosen so that the
// real orientation is the identity at the first gyro sample: a gyro integration that starts at
// the identity lives in the same frame as the truth.
class SynthClip {
 public:
  // `scene` is an 8-bit BGR photograph; the motion comes from options.profile.
  SynthClip(const SynthOptions& options, const cv::Mat& scene);
  // The motion of a real recording instead: its gyro, integrated, is the real camera, and its
  // offline Gaussian smoothing (sigma `intended_sigma_s`) is taken as the intended path. The
  // clip starts at the log's first gyro sample + options.sensor_margin_s; its duration must fit.
  SynthClip(const SynthOptions& options, const cv::Mat& scene,
            const std::vector<core::GyroSample>& real_gyro, double intended_sigma_s = 0.5);

  int frame_count() const { return static_cast<int>(log_.frames.size()); }
  // Gyro (with noise and bias), OIS (when enabled), frame timing and intrinsics.
  const core::SensorLog& log() const { return log_; }
  const core::Intrinsics& intrinsics() const { return *log_.intrinsics; }
  const SynthOptions& options() const { return options_; }

  // True paths (world->camera), sampled at every gyro sample time.
  const core::smoothing::PosePath& intended_path() const { return intended_; }
  const core::smoothing::PosePath& camera_path() const { return camera_; }
  // The intended orientation at each frame's centre time: what a perfect stabilizer outputs.
  core::smoothing::PosePath intended_at_frames() const;

  // Renders frame k (8-bit BGR, width x height).
  void render(int k, cv::Mat& out);

  core::Quat real_orientation(core::TimeNs t) const;
  core::Quat intended_orientation(core::TimeNs t) const;
  Eigen::Vector2d ois_offset(core::TimeNs t) const;

 private:
  void build(const cv::Mat& scene);

  SynthOptions options_;
  // The motion, in seconds of the synthetic clock (0 = first gyro sample).
  std::function<core::Quat(double)> raw_real_;
  std::function<core::Quat(double)> raw_intended_;
  core::Quat reference_inv_;
  cv::Mat scene_;
  cv::Matx33d scene_k_;
  core::SensorLog log_;
  core::smoothing::PosePath intended_;
  core::smoothing::PosePath camera_;
  cv::Mat map_;
  double ois_max_px_ = 0.0;
};

}  // namespace dvs::video::synth
