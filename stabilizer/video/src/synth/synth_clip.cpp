#include "dvs/video/synth/synth_clip.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include <stdexcept>
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/smoothing/baselines.hpp"

namespace dvs::video::synth {

using core::Quat;
using core::TimeNs;
using core::smoothing::rotation_log;

namespace {
double seconds(TimeNs t) {
  return static_cast<double>(t) * 1e-9;
}
TimeNs to_ns(double s) {
  return static_cast<TimeNs>(std::llround(s * 1e9));
}

void check(const SynthOptions& o) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("synthetic clip: " + what);
  };
  if (o.width < 16 || o.height < 16)
    fail("frame size must be at least 16x16");
  if (!(o.fps > 0.0))
    fail("fps must be positive");
  if (!(o.duration_s > 0.0))
    fail("duration must be positive");
  if (!(o.width_over_focal > 0.05 && o.width_over_focal < 5.0))
    fail("W/f must be in (0.05, 5)");
  if (o.readout_ms < 0.0 || o.readout_ms * 1e-3 > 1.0 / o.fps) {
    fail("readout must be between 0 and one frame interval");
  }
  if (!(o.gyro_hz >= 50.0))
    fail("gyro rate must be at least 50 Hz");
  if (o.gyro_noise_rad_s < 0.0)
    fail("gyro noise must be non-negative");
  if (o.ois && !(o.ois_hz >= 10.0))
    fail("OIS rate must be at least 10 Hz");
  if (!(o.scene_fov_scale > 0.2))
    fail("scene FOV scale must be above 0.2");
  if (o.translation_scale && !(*o.translation_scale >= 0.0 && std::isfinite(*o.translation_scale)))
    fail("translation scale must be a finite number >= 0, got " +
         std::to_string(*o.translation_scale));
  if (o.near_depth_m && !(*o.near_depth_m >= 0.0 && std::isfinite(*o.near_depth_m)))
    fail("near-plane depth must be a finite number of metres >= 0 (0 = no near plane), got " +
         std::to_string(*o.near_depth_m));
  if (!(o.near_extent > 0.0 && o.near_extent <= 3.0))
    fail("near-plane extent must be in (0, 3] (fraction of the view), got " +
         std::to_string(o.near_extent));
}
}  // namespace

cv::Mat near_texture_from_scene(const cv::Mat& scene, double aspect_w_over_h) {
  if (scene.empty() || !(aspect_w_over_h > 0.0)) {
    throw std::invalid_argument("near texture: empty scene or bad aspect");
  }
  cv::Mat mirrored;
  cv::flip(scene, mirrored, 1);
  double w = 0.8 * scene.cols, h = w / aspect_w_over_h;
  if (h > 0.8 * scene.rows) {
    h = 0.8 * scene.rows;
    w = h * aspect_w_over_h;
  }
  const int iw = std::max(2, static_cast<int>(std::lround(w)));
  const int ih = std::max(2, static_cast<int>(std::lround(h)));
  return mirrored(cv::Rect((scene.cols - iw) / 2, (scene.rows - ih) / 2, iw, ih)).clone();
}

SynthClip::SynthClip(const SynthOptions& options, const cv::Mat& scene, const cv::Mat& near_texture)
    : options_(options) {
  check(options);
  const MotionProfile profile = motion_profile(options.profile);
  translation_scale_ = options.translation_scale.value_or(profile.translation_scale);
  if (!options_.near_depth_m) {
    options_.near_depth_m = profile.near_depth_m;
  }
  const auto motion = std::make_shared<CameraMotion>(profile, options.seed, translation_scale_);
  raw_real_ = [motion](double t) { return motion->real(t); };
  raw_intended_ = [motion](double t) { return motion->intended(t); };
  raw_translation_ = [motion](double t) { return motion->translation(t); };
  build(scene, near_texture);
}

SynthClip::SynthClip(const SynthOptions& options, const cv::Mat& scene,
                     const std::vector<core::GyroSample>& real_gyro, double intended_sigma_s,
                     const cv::Mat& near_texture)
    : options_(options) {
  check(options);
  if (options.translation_scale.value_or(0.0) != 0.0) {
    throw std::invalid_argument(
        "synthetic clip: a recorded gyro log carries no translation (translation scale must be "
        "0)");
  }
  options_.near_depth_m = options.near_depth_m.value_or(0.0);
  if (real_gyro.size() < 2) {
    throw std::invalid_argument("synthetic clip: the gyro log holds fewer than 2 samples");
  }
  const auto track =
      std::make_shared<core::OrientationTrack>(core::OrientationTrack::from_gyro(real_gyro));
  const TimeNs t0 = track->front_time();
  const double needed = options.duration_s + 2.0 * options.sensor_margin_s +
                        options.first_frame_ns * 1e-9 - options.sensor_margin_s;
  const double have = seconds(track->back_time() - t0);
  if (have < needed) {
    throw std::invalid_argument("synthetic clip: the gyro log spans " + std::to_string(have) +
                                " s, the clip needs " + std::to_string(needed) + " s");
  }
  // The intended path: offline Gaussian smoothing of the log, tabulated every 5 ms.
  auto intended = std::make_shared<core::smoothing::PosePath>();
  core::smoothing::GaussianOptions g;
  g.sigma_ns = to_ns(intended_sigma_s);
  const auto real_at = [track](TimeNs t) { return track->at(t).q; };
  for (TimeNs t = t0; t <= track->back_time(); t += 5'000'000) {
    intended->push_back(t, core::smoothing::gaussian_smoothed(real_at, t, g));
  }
  raw_real_ = [track, t0](double t) { return track->at(t0 + to_ns(t)).q; };
  raw_intended_ = [intended, t0](double t) { return intended->at(t0 + to_ns(t)); };
  raw_translation_ = [](double) { return Eigen::Vector3d::Zero().eval(); };
  build(scene, near_texture);
}

void SynthClip::build(const cv::Mat& scene, const cv::Mat& near_texture) {
  const SynthOptions& options = options_;
  if (scene.empty() || scene.type() != CV_8UC3) {
    throw std::invalid_argument("synthetic clip: the scene must be an 8-bit colour image");
  }
  scene_ = scene;
  core::Intrinsics k;
  k.width = options.width;
  k.height = options.height;
  k.fx = k.fy = options.width / options.width_over_focal;
  k.cx = 0.5 * options.width;
  k.cy = 0.5 * options.height;
  if (options.lens) {
    lens_ = options.lens->scaled_to(options.width, options.height);
    k = lens_.intrinsics();
    lens_path_ = !lens_.is_pinhole();
  } else {
    lens_ = core::LensModel::pinhole(k);
  }
  log_.intrinsics = k;
  if (lens_path_) {
    rays_.resize(static_cast<std::size_t>(options.width) * options.height);
    for (int y = 0; y < options.height; ++y) {
      for (int x = 0; x < options.width; ++x) {
        rays_[static_cast<std::size_t>(y) * options.width + x] =
            lens_.unproject({static_cast<double>(x), static_cast<double>(y)}).ray.cast<float>();
      }
    }
  }
  log_.source = "dvs_synth " + options.profile + " seed " + std::to_string(options.seed);
  ois_max_px_ = options.ois_max_px > 0.0 ? options.ois_max_px : 0.02 * options.width;

  // The photograph's camera: its width spans scene_fov_scale times the output's horizontal FOV
  // (through a lens: the angle of the frame's left and right edges).
  double half_fov = std::atan(0.5 * options.width / k.fx);
  if (lens_path_) {
    const Eigen::Vector3d l = lens_.unproject({0.0, k.cy}).ray;
    const Eigen::Vector3d r = lens_.unproject({static_cast<double>(options.width), k.cy}).ray;
    half_fov = 0.5 * (std::atan2(-l.x(), l.z()) + std::atan2(r.x(), r.z()));
  }
  half_fov *= options.scene_fov_scale;
  const double fs = 0.5 * scene.cols / std::tan(std::min(half_fov, 1.45));
  scene_k_ = cv::Matx33d(fs, 0, 0.5 * scene.cols, 0, fs, 0.5 * scene.rows, 0, 0, 1);

  const TimeNs frame_step = to_ns(1.0 / options.fps);
  const int n_frames = std::max(1, static_cast<int>(std::floor(options.duration_s * options.fps)));
  const TimeNs readout = to_ns(options.readout_ms * 1e-3);
  for (int f = 0; f < n_frames; ++f) {
    log_.frames.push_back({options.first_frame_ns + to_ns(f / options.fps),
                           to_ns(options.exposure_ms * 1e-3), readout});
  }
  (void)frame_step;
  const TimeNs begin = options.first_frame_ns - to_ns(options.sensor_margin_s);
  const TimeNs end = log_.frames.back().t_start_ns + readout + to_ns(options.sensor_margin_s);
  reference_inv_ = core::conjugate(raw_real_(seconds(begin)));
  // The world frame is the camera's at `begin`: rotate the motion's centres into it and put the
  // origin at the centre then.
  reference_rotation_ = core::to_rotation_matrix(raw_real_(seconds(begin)));
  reference_centre_ = raw_translation_(seconds(begin));

  const double depth = options.near_depth_m.value_or(0.0);
  if (depth > 0.0) {
    NearPlane plane;
    plane.depth_m = depth;
    // Covers near_extent of the reference view: half-width = extent * (W/2) / f at unit depth.
    const double hx = options.near_extent * 0.5 * options.width_over_focal;
    const double hy = hx * options.height / options.width;
    plane.half_width_m = hx * depth;
    plane.half_height_m = hy * depth;
    const cv::Mat tex =
        near_texture.empty()
            ? near_texture_from_scene(scene, static_cast<double>(options.width) / options.height)
            : near_texture;
    if (tex.type() != CV_8UC3 || tex.cols < 2 || tex.rows < 2) {
      throw std::invalid_argument("synthetic clip: the near texture must be an 8-bit colour image");
    }
    near_texture_ = tex;
    plane.texture_size = tex.size();
    // Board coordinates u in [-hx, hx] x [-hy, hy] span the texture edge to edge (texel centres at
    // integers, as cv::remap reads them).
    near_k_ = cv::Matx33d(tex.cols / (2.0 * hx), 0, 0.5 * (tex.cols - 1), 0, tex.rows / (2.0 * hy),
                          0.5 * (tex.rows - 1), 0, 0, 1);
    near_ = plane;
    near_map_.create(options.height, options.width, CV_32FC2);
    near_mask_.create(options.height, options.width, CV_8U);
  }

  std::mt19937_64 rng(options.seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> noise(0.0, 1.0);
  // The accelerometer's noise has its own stream: adding it left every gyro draw as it was.
  std::mt19937_64 accel_rng(options.seed ^ 0x2545f4914f6cdd1dULL);
  // Level = up is -y of the motion's own frame (its intended path has no mean roll); the world
  // frame is the camera's at `begin`, so up there is R(reference) · up_motion.
  const double roll = options.gravity_roll_deg * M_PI / 180.0;
  const Eigen::Vector3d up_motion(std::sin(roll), -std::cos(roll), 0.0);
  up_world_ = (reference_rotation_ * up_motion).normalized();
  constexpr double kGravity = 9.80665;
  const double h_acc = 2e-3;  // central difference of the camera centre (s)
  const double dt = 1.0 / options.gyro_hz;
  Quat previous = real_orientation(begin - to_ns(dt));
  for (long i = 0;; ++i) {
    const TimeNs t = begin + to_ns(i * dt);
    if (t > end)
      break;
    const Quat q = real_orientation(t);
    const Quat prev_q = i == 0 ? previous : camera_.q.back();
    const TimeNs prev_t = i == 0 ? t - to_ns(dt) : camera_.t_ns.back();
    // The physical body rate: the integration step q_i = exp(omega_i dt)* ⊗ q_{i-1}, inverted
    // exactly (gyro_integration.hpp).
    Eigen::Vector3d omega = rotation_log(prev_q * core::conjugate(q)) / seconds(t - prev_t);
    omega += options.gyro_bias_rad_s;
    for (int a = 0; a < 3; ++a) {
      omega[a] += options.gyro_noise_rad_s * noise(rng);
    }
    log_.gyro.push_back({t, omega});
    camera_.push_back(t, q);
    intended_.push_back(t, intended_orientation(t));
    const Eigen::Vector3d c = camera_centre(t);
    if (near_ && c.z() > 0.8 * near_->depth_m) {
      throw std::invalid_argument(
          "synthetic clip: the camera comes within " + std::to_string(near_->depth_m - c.z()) +
          " m of the near plane at " + std::to_string(near_->depth_m) +
          " m (at most 80% of the depth may be crossed: lower the translation or the duration, "
          "or move the plane further)");
    }
    translation_.push_back({t, c});
    const Eigen::Vector3d acc =
        (camera_centre(t + to_ns(h_acc)) - 2.0 * c + camera_centre(t - to_ns(h_acc))) /
        (h_acc * h_acc);
    Eigen::Vector3d f = core::to_rotation_matrix(q) * (kGravity * up_world_ + acc);
    for (int a = 0; a < 3; ++a) {
      f[a] += options.accel_noise_m_s2 * noise(accel_rng);
    }
    accel_.push_back(f);
  }
  if (options.ois) {
    const double odt = 1.0 / options.ois_hz;
    for (long i = 0;; ++i) {
      const TimeNs t = begin + to_ns(i * odt);
      if (t > end)
        break;
      const Eigen::Vector2d o = ois_offset(t);
      log_.ois.push_back({t, o.x(), o.y()});
    }
  }
  map_.create(options.height, options.width, CV_32FC2);
}

Quat SynthClip::real_orientation(TimeNs t) const {
  return core::normalized(raw_real_(seconds(t)) * reference_inv_);
}

Quat SynthClip::intended_orientation(TimeNs t) const {
  return core::normalized(raw_intended_(seconds(t)) * reference_inv_);
}

Eigen::Vector3d SynthClip::camera_centre(TimeNs t) const {
  return reference_rotation_ * (raw_translation_(seconds(t)) - reference_centre_);
}

Eigen::Vector2d SynthClip::ois_offset(TimeNs t) const {
  if (!options_.ois) {
    return Eigen::Vector2d::Zero();
  }
  // A shake s (camera-frame rotation vector) moves the image centre by f (s_y, -s_x); the lens
  // cancels `gain` of it within its travel. (A real OIS high-passes its own gyro; knowing the
  // true shake is the simplification here.)
  const Eigen::Vector3d s =
      rotation_log(raw_real_(seconds(t)) * core::conjugate(raw_intended_(seconds(t))));
  const double f = log_.intrinsics->fx;
  const double ox = std::clamp(-options_.ois_gain * f * s.y(), -ois_max_px_, ois_max_px_);
  const double oy = std::clamp(options_.ois_gain * f * s.x(), -ois_max_px_, ois_max_px_);
  return {ox, oy};
}

core::smoothing::PosePath SynthClip::intended_at_frames() const {
  core::smoothing::PosePath p;
  for (const auto& f : log_.frames) {
    p.push_back(f.centre_ns(), intended_orientation(f.centre_ns()));
  }
  return p;
}

TimeNs SynthClip::row_time(const core::FrameTiming& frame, double y) const {
  return frame.t_start_ns +
         static_cast<TimeNs>(static_cast<double>(frame.readout_ns) * y / options_.height);
}

Eigen::Vector3d SynthClip::pixel_ray(double x, double y, const Eigen::Vector2d& o) const {
  if (o.x() == 0.0 && o.y() == 0.0 && x == std::floor(x) && y == std::floor(y) && x >= 0 &&
      y >= 0 && x < options_.width && y < options_.height) {
    return rays_[static_cast<std::size_t>(y) * options_.width + static_cast<std::size_t>(x)]
        .cast<double>();
  }
  return lens_.shifted(o.x(), o.y()).unproject({x, y}).ray;
}

SynthClip::RowCameras SynthClip::row_cameras(TimeNs t, bool rays) const {
  const core::Intrinsics& in = *log_.intrinsics;
  const Eigen::Matrix3d r = core::to_rotation_matrix(real_orientation(t));
  const Eigen::Vector2d o = ois_offset(t);
  // Output pixel -> direction d = R^T K(o)^-1 p -> scene pixel K_s d. (Through a lens, the rays
  // are K(o)^-1 p's replacement, and the matrices below start from them.)
  const cv::Matx33d kinv = rays ? cv::Matx33d::eye()
                                : cv::Matx33d(1.0 / in.fx, 0, -(in.cx + o.x()) / in.fx, 0,
                                              1.0 / in.fy, -(in.cy + o.y()) / in.fy, 0, 0, 1);
  const cv::Matx33d rt(r(0, 0), r(1, 0), r(2, 0), r(0, 1), r(1, 1), r(2, 1), r(0, 2), r(1, 2),
                       r(2, 2));
  RowCameras cams;
  cams.far = scene_k_ * rt * kinv;
  if (near_) {
    const Eigen::Vector3d c = camera_centre(t);
    const double d = near_->depth_m;
    const cv::Matx33d a(d - c.z(), 0, c.x(), 0, d - c.z(), c.y(), 0, 0, d);
    cams.near = a * rt * kinv;
  }
  return cams;
}

namespace {
// Board test and texel of u ~ m p: on the board when w > 0 (in front) and |u| within the half
// extents.
bool on_board(double ux, double uy, double w, double hx, double hy) {
  return w > 0.0 && std::abs(ux) <= hx * w && std::abs(uy) <= hy * w;
}
}  // namespace

ScenePoint SynthClip::trace(int k, double x, double y) const {
  if (k < 0 || k >= frame_count()) {
    throw std::out_of_range("synthetic clip: frame " + std::to_string(k) + " of " +
                            std::to_string(frame_count()));
  }
  const TimeNs t = row_time(log_.frames[k], y);
  const RowCameras cams = row_cameras(t, lens_path_);
  cv::Vec3d p(x, y, 1.0);
  if (lens_path_) {
    // Exact (double) unprojection, not render()'s float cache.
    const Eigen::Vector2d o = ois_offset(t);
    const Eigen::Vector3d ray = lens_.shifted(o.x(), o.y()).unproject({x, y}).ray;
    p = cv::Vec3d(ray.x(), ray.y(), ray.z());
  }
  if (near_) {
    const double hx = near_->half_width_m / near_->depth_m;
    const double hy = near_->half_height_m / near_->depth_m;
    const cv::Vec3d u = cams.near * p;
    if (on_board(u[0], u[1], u[2], hx, hy)) {
      const cv::Vec3d tx = near_k_ * cv::Vec3d(u[0] / u[2], u[1] / u[2], 1.0);
      return {true, {tx[0], tx[1]}};
    }
  }
  const cv::Vec3d s = cams.far * p;
  return {false, {s[0] / s[2], s[1] / s[2]}};
}

void SynthClip::render_lens_row(int y, TimeNs t, std::vector<Eigen::Vector3d>& rays) {
  const int w = options_.width;
  const Eigen::Vector2d o = ois_offset(t);
  for (int x = 0; x < w; ++x) {
    rays[static_cast<std::size_t>(x)] = pixel_ray(x, y, o);
  }
  const RowCameras cams = row_cameras(t, true);
  const double lo_x = -4.0 * scene_.cols, hi_x = 5.0 * scene_.cols;
  const double lo_y = -4.0 * scene_.rows, hi_y = 5.0 * scene_.rows;
  auto* dst = map_.ptr<cv::Vec2f>(y);
  for (int x = 0; x < w; ++x) {
    const Eigen::Vector3d& d = rays[static_cast<std::size_t>(x)];
    const cv::Vec3d v = cams.far * cv::Vec3d(d.x(), d.y(), d.z());
    // As in render(): a direction behind the scene camera is pinned far away.
    const double inv = v[2] > 1e-9 ? 1.0 / v[2] : 1e9;
    dst[x][0] = static_cast<float>(std::clamp(v[0] * inv, lo_x, hi_x));
    dst[x][1] = static_cast<float>(std::clamp(v[1] * inv, lo_y, hi_y));
  }
  if (!near_) {
    return;
  }
  const double hx = near_->half_width_m / near_->depth_m;
  const double hy = near_->half_height_m / near_->depth_m;
  auto* ndst = near_map_.ptr<cv::Vec2f>(y);
  auto* mask = near_mask_.ptr<std::uint8_t>(y);
  for (int x = 0; x < w; ++x) {
    const Eigen::Vector3d& d = rays[static_cast<std::size_t>(x)];
    const cv::Vec3d u = cams.near * cv::Vec3d(d.x(), d.y(), d.z());
    const bool hit = on_board(u[0], u[1], u[2], hx, hy);
    mask[x] = hit ? 255 : 0;
    ndst[x][0] = hit ? static_cast<float>(near_k_(0, 0) * u[0] / u[2] + near_k_(0, 2)) : -1.0f;
    ndst[x][1] = hit ? static_cast<float>(near_k_(1, 1) * u[1] / u[2] + near_k_(1, 2)) : -1.0f;
  }
}

void SynthClip::render(int k, cv::Mat& out) {
  if (k < 0 || k >= frame_count()) {
    throw std::out_of_range("synthetic clip: frame " + std::to_string(k) + " of " +
                            std::to_string(frame_count()));
  }
  const core::FrameTiming& frame = log_.frames[k];
  const int h = options_.height;
  const int w = options_.width;
  const double lo_x = -4.0 * scene_.cols, hi_x = 5.0 * scene_.cols;
  const double lo_y = -4.0 * scene_.rows, hi_y = 5.0 * scene_.rows;
  const bool near = near_.has_value();
  const double hx = near ? near_->half_width_m / near_->depth_m : 0.0;
  const double hy = near ? near_->half_height_m / near_->depth_m : 0.0;
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& range) {
    std::vector<Eigen::Vector3d> row_rays(lens_path_ ? static_cast<std::size_t>(w) : 0);
    for (int y = range.start; y < range.end; ++y) {
      const TimeNs t_row =
          frame.t_start_ns + static_cast<TimeNs>(static_cast<double>(frame.readout_ns) * y / h);
      if (lens_path_) {
        render_lens_row(y, t_row, row_rays);
        continue;
      }
      const RowCameras cams = row_cameras(t_row);
      const cv::Matx33d& m = cams.far;
      const double yy = y;
      const double bx = m(0, 1) * yy + m(0, 2), by = m(1, 1) * yy + m(1, 2),
                   bz = m(2, 1) * yy + m(2, 2);
      auto* dst = map_.ptr<cv::Vec2f>(y);
      for (int x = 0; x < w; ++x) {
        // A direction behind the scene camera (or absurdly far out) is pinned a few photo widths
        // away: remap's reflecting border then stays cheap and the pixel shows mirrored scene.
        const double z = m(2, 0) * x + bz;
        const double inv = z > 1e-9 ? 1.0 / z : 1e9;
        dst[x][0] = static_cast<float>(std::clamp((m(0, 0) * x + bx) * inv, lo_x, hi_x));
        dst[x][1] = static_cast<float>(std::clamp((m(1, 0) * x + by) * inv, lo_y, hi_y));
      }
      if (!near) {
        continue;
      }
      const cv::Matx33d& n = cams.near;
      const double nbx = n(0, 1) * yy + n(0, 2), nby = n(1, 1) * yy + n(1, 2),
                   nbz = n(2, 1) * yy + n(2, 2);
      auto* ndst = near_map_.ptr<cv::Vec2f>(y);
      auto* mask = near_mask_.ptr<std::uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        const double ux = n(0, 0) * x + nbx, uy = n(1, 0) * x + nby, uw = n(2, 0) * x + nbz;
        const bool hit = on_board(ux, uy, uw, hx, hy);
        mask[x] = hit ? 255 : 0;
        if (hit) {
          const double inv = 1.0 / uw;
          ndst[x][0] = static_cast<float>(near_k_(0, 0) * ux * inv + near_k_(0, 2));
          ndst[x][1] = static_cast<float>(near_k_(1, 1) * uy * inv + near_k_(1, 2));
        } else {
          ndst[x][0] = ndst[x][1] = -1.0f;  // unused: outside the board
        }
      }
    }
  });
  cv::remap(scene_, out, map_, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  if (near) {
    cv::remap(near_texture_, near_out_, near_map_, cv::noArray(), cv::INTER_LINEAR,
              cv::BORDER_REPLICATE);
    near_out_.copyTo(out, near_mask_);
  }
}

}  // namespace dvs::video::synth
