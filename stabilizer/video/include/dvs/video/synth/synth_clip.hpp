#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/sensors/reference_camera.hpp"
#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/video/synth/motion_profile.hpp"

namespace dvs::video::synth {

struct SynthOptions {
  std::string profile = "walking";
  std::uint64_t seed = 1;
  int width = core::kReferenceCamera.width;
  int height = core::kReferenceCamera.height;
  double fps = 30.0;
  double duration_s = 10.0;
  double width_over_focal = core::kReferenceWidthOverFocal;  // W / f
  double readout_ms = 25.0;   // rolling-shutter readout, top to bottom; 0 = global shutter
  double exposure_ms = 10.0;  // logged only (no motion blur is rendered)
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
  // Multiplies the profile's camera translation; unset = the profile's default (1 for parallax,
  // 0 for the others, so their clips stay pure rotations). Must stay unset or 0 with a recorded
  // gyro log (a gyro cannot see translation, so the log holds none).
  std::optional<double> translation_scale;
  // Depth in metres of the near textured board (a fronto-parallel plane z = D of the world frame);
  // unset = the profile's default (2.5 for parallax, none for the others); 0 = no near plane.
  std::optional<double> near_depth_m;
  // The board is centred on the reference view (the camera at the first gyro sample) and covers
  // this fraction of its width and of its height (0.75: 56% of the frame).
  double near_extent = 0.75;
  // The camera's lens (any size: scaled to width x height). Unset = the pinhole of
  // width_over_focal. With a lens, every pixel's ray comes through it (a fisheye clip with exact
  // truth) and the log's intrinsics are the lens's; width_over_focal is not used.
  std::optional<core::LensModel> lens;
  // The accelerometer: specific force (gravity + the camera centre's acceleration) in the camera
  // frame, m/s^2, one sample per gyro sample (accel()). The intended path is level against
  // gravity unless gravity_roll_deg is set: then it is held rolled by that much (camera_roll's
  // sign, horizon/gravity_estimator.hpp), a crooked hold for the horizon lock to straighten.
  double gravity_roll_deg = 0.0;
  double accel_noise_m_s2 = 0.05;  // white noise, standard deviation per sample and axis
  core::TimeNs first_frame_ns = 1'000'000'000;  // gyro clock of the first frame's first row
  double sensor_margin_s = 1.0;                 // gyro / OIS logged this long before and after
};

// The near textured plane: the board z = depth_m of the world frame, |x| <= half_width_m,
// |y| <= half_height_m, its texture stretched over it.
struct NearPlane {
  double depth_m = 0.0;
  double half_width_m = 0.0;
  double half_height_m = 0.0;
  cv::Size texture_size;
};

// Where the ray of an output pixel lands: on the near board (texel of the near texture) or on the
// scene at infinity (pixel of the photograph, before the mirrored continuation).
struct ScenePoint {
  bool near = false;
  cv::Point2d texel;
};

// The camera centre (world frame, metres) at one gyro sample.
struct TranslationSample {
  core::TimeNs t_ns = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};

// The default near texture made from the scene photograph: mirrored left-right and cropped to
// its central 80% at the board's aspect, so that it differs from the far scene at every point.
cv::Mat near_texture_from_scene(const cv::Mat& scene, double aspect_w_over_h);

// A synthetic shaky clip with exact ground truth. The scene is a photograph on the plane at
// infinity seen by a reference camera at the world origin (so every frame is a rotation
// homography of it); the camera orientation is exp(shake) ⊗ intended from a CameraMotion; each
// row y of frame k is rendered with the true orientation and lens offset at its own read time
// t0_k + readout * y / H, through p = K(o(t)) R(t) d. The world frame is chosen so that the
// real orientation is the identity at the first gyro sample: a gyro integration that starts at
// the identity lives in the same frame as the truth.
//
// Parallax (options.near_depth_m > 0): the camera also translates, its centre c(t) in the world
// frame (the origin is the camera centre at the first gyro sample), and a textured board
// z = D lies in front of the scene. The ray of pixel p, d = R(t)^T K(o(t))^-1 p in the world,
// meets the board at X = c + d (D - c_z) / d_z; its board coordinates u = (X_x, X_y) / D are
//   u ~ A R(t)^T K(o(t))^-1 p,   A = [[D - c_z, 0, c_x], [0, D - c_z, c_y], [0, 0, D]],
// the inverse of the plane-induced homography p ~ K R (I - c n^T / D) (u, 1) with n = (0, 0, 1)
// (Sherman-Morrison). Pixels whose u falls on the board (and d_z > 0) show the near texture,
// the others the scene at infinity, which translation does not move. Each row uses its own
// read time for R, c and o, so the rolling shutter stays exact for both layers.
class SynthClip {
 public:
  // `scene` is an 8-bit BGR photograph; the motion comes from options.profile. `near_texture`
  // (8-bit BGR) covers the near board; empty = near_texture_from_scene(scene).
  SynthClip(const SynthOptions& options, const cv::Mat& scene,
            const cv::Mat& near_texture = cv::Mat());
  // The motion of a real recording instead: its gyro, integrated, is the real camera, and its
  // offline Gaussian smoothing (sigma `intended_sigma_s`) is taken as the intended path. The
  // clip starts at the log's first gyro sample + options.sensor_margin_s; its duration must fit.
  // No translation: a near plane (options.near_depth_m) is allowed but shows no parallax.
  SynthClip(const SynthOptions& options, const cv::Mat& scene,
            const std::vector<core::GyroSample>& real_gyro, double intended_sigma_s = 0.5,
            const cv::Mat& near_texture = cv::Mat());

  int frame_count() const { return static_cast<int>(log_.frames.size()); }
  // Gyro (with noise and bias), OIS (when enabled), frame timing and intrinsics.
  const core::SensorLog& log() const { return log_; }
  const core::Intrinsics& intrinsics() const { return *log_.intrinsics; }
  // The lens every frame is rendered through (the pinhole of intrinsics() without options.lens).
  const core::LensModel& lens() const { return lens_; }
  // Accelerometer, one per log().gyro sample (m/s^2, camera frame; see SynthOptions).
  const std::vector<Eigen::Vector3d>& accel() const { return accel_; }
  // The true "up" (unit, against gravity) in the clip's world frame.
  const Eigen::Vector3d& up_world() const { return up_world_; }
  const SynthOptions& options() const { return options_; }

  // True paths (world->camera), sampled at every gyro sample time.
  const core::smoothing::PosePath& intended_path() const { return intended_; }
  const core::smoothing::PosePath& camera_path() const { return camera_; }
  // The intended orientation at each frame's centre time: what a perfect stabilizer outputs.
  core::smoothing::PosePath intended_at_frames() const;
  // The true camera centre at every gyro sample time (all zero without translation).
  const std::vector<TranslationSample>& translation_path() const { return translation_; }
  // The translation scale and the near board in effect (profile defaults resolved).
  double translation_scale() const { return translation_scale_; }
  const std::optional<NearPlane>& near_plane() const { return near_; }
  // The photograph's camera (a pinhole at the world origin looking down +z).
  const cv::Matx33d& scene_camera() const { return scene_k_; }

  // Renders frame k (8-bit BGR, width x height).
  void render(int k, cv::Mat& out);

  core::Quat real_orientation(core::TimeNs t) const;
  core::Quat intended_orientation(core::TimeNs t) const;
  Eigen::Vector2d ois_offset(core::TimeNs t) const;
  // Camera centre in the world frame (metres).
  Eigen::Vector3d camera_centre(core::TimeNs t) const;
  // Exactly what render() samples for output pixel (x, y) of frame k (y may be fractional: the
  // row time is t0 + readout y / H).
  ScenePoint trace(int k, double x, double y) const;

 private:
  // Output pixel -> scene pixel (far) and -> board coordinates u (near) at one row time.
  struct RowCameras {
    cv::Matx33d far;
    cv::Matx33d near;
  };
  // rays = false: the matrices take output pixels (pinhole); true: camera-frame rays.
  RowCameras row_cameras(core::TimeNs t, bool rays = false) const;
  // The camera-frame ray of output pixel (x, y) at a lens shift o (the cache when o = 0).
  Eigen::Vector3d pixel_ray(double x, double y, const Eigen::Vector2d& o) const;
  core::TimeNs row_time(const core::FrameTiming& frame, double y) const;
  // One row of the remap maps through the lens (options.lens), read at time t.
  void render_lens_row(int y, core::TimeNs t, std::vector<Eigen::Vector3d>& rays);
  void build(const cv::Mat& scene, const cv::Mat& near_texture);

  SynthOptions options_;
  // The motion, in seconds of the synthetic clock (0 = first gyro sample).
  std::function<core::Quat(double)> raw_real_;
  std::function<core::Quat(double)> raw_intended_;
  std::function<Eigen::Vector3d(double)> raw_translation_;  // camera centre, motion's frame
  double translation_scale_ = 0.0;
  core::Quat reference_inv_;
  Eigen::Matrix3d reference_rotation_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d reference_centre_ = Eigen::Vector3d::Zero();
  std::optional<NearPlane> near_;
  cv::Mat near_texture_;
  cv::Matx33d near_k_;  // board coordinates u -> texel
  std::vector<TranslationSample> translation_;
  cv::Mat near_map_;
  cv::Mat near_mask_;
  cv::Mat near_out_;
  cv::Mat scene_;
  cv::Matx33d scene_k_;
  core::SensorLog log_;
  core::smoothing::PosePath intended_;
  core::smoothing::PosePath camera_;
  cv::Mat map_;
  double ois_max_px_ = 0.0;
  core::LensModel lens_;
  bool lens_path_ = false;
  std::vector<Eigen::Vector3f> rays_;  // per pixel, row-major, lens without OIS shift
  std::vector<Eigen::Vector3d> accel_;
  Eigen::Vector3d up_world_ = Eigen::Vector3d(0, -1, 0);
};

}  // namespace dvs::video::synth
