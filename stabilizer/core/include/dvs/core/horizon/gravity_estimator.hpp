#pragma once

#include <Eigen/Core>
#include <optional>

#include "dvs/core/quaternion.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core::horizon {

// One accelerometer sample: the specific force in the camera frame (x right, y down, z forward),
// the same axes as the gyro. At rest it points up, away from the ground: a level camera reads
// (0, -g, 0). Any unit (m/s^2, or g as a .gcsv stores it): only the direction is used.
struct AccelSample {
  TimeNs t_ns = 0;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
};

struct GravityFilterOptions {
  // Time constant tau of the accelerometer correction (s). Shorter follows the accelerometer's
  // walking bob and swing; longer leans on the gyro integration (and its drift) for longer.
  double time_constant_s = 4.0;
  // Samples whose magnitude is this fraction above or below the running mean magnitude are
  // skipped (a jolt, a turn's centripetal push): they say little about where down is.
  double max_magnitude_deviation = 0.3;
  void validate() const;  // throws std::invalid_argument
};

// Where "up" is in the world frame of the gyro integration (the frame q_r maps to the camera),
// from the accelerometer fused with the gyro: a complementary filter. The gyro carries the
// camera's rotation exactly at every time scale (the pose q_r at each accelerometer sample
// turns the measurement into the world frame), and the accelerometer's direction pulls the
// estimate with time constant tau, which averages its linear accelerations out.
//
// The loop is proportional-integral: u turns towards each measurement m about u x m at
// kp·e + b (kp = 1/tau, e = u x m), and b integrates ki·e (ki = kp^2/4, critically damped).
// A constant gyro bias makes the integrated world frame turn at a constant rate, so "up"
// drifts in it at a constant rate; the integral term b learns that rate, so the estimate has no
// steady lag behind it (a plain complementary filter would lag by tau times the drift rate).
// The bias about the vertical (yaw) does not move "up" and is not observable here.
//
// The first tau seconds converge faster (the gain is at least 1/elapsed), so the estimate does
// not start from a single jolted sample.
class GravityEstimator {
 public:
  explicit GravityEstimator(const GravityFilterOptions& options = {});

  // `world_to_camera` is the real orientation q_r at sample.t_ns. Samples must come in
  // increasing time (older ones are ignored and counted); zero or non-finite ones are ignored.
  void push(const AccelSample& sample, const Quat& world_to_camera);

  bool ready() const { return up_.has_value(); }
  // Unit "up" in the world frame; nullopt before the first sample.
  std::optional<Eigen::Vector3d> up_world() const { return up_; }
  // The drift rate the integral term has learnt (rad/s, world frame).
  const Eigen::Vector3d& drift_rate() const { return drift_; }
  std::optional<TimeNs> last_time() const { return last_t_; }
  long used_samples() const { return used_; }
  long skipped_samples() const { return skipped_; }
  const GravityFilterOptions& options() const { return options_; }

 private:
  GravityFilterOptions options_;
  std::optional<Eigen::Vector3d> up_;
  Eigen::Vector3d drift_ = Eigen::Vector3d::Zero();
  std::optional<TimeNs> first_t_, last_t_;
  double mean_magnitude_ = 0.0;
  long used_ = 0;
  long skipped_ = 0;
};

// The roll of a camera (world -> camera `q`) against "up" (world frame): the angle from the
// image's up direction (-y) to the projection of world up on the image plane, positive towards
// +x (image right). 0 = level. Undefined (returns 0, tilt_sin ~ 0) when the camera looks straight
// up or down; `tilt_sin`, when given, receives |projection|, the sine of the angle between the
// optical axis and the vertical.
double camera_roll(const Quat& q, const Eigen::Vector3d& up_world, double* tilt_sin = nullptr);

// q turned about its own optical axis so that its roll grows by `delta` (rad): Rz(delta) ⊗ q.
Quat roll_by(const Quat& q, double delta);

}  // namespace dvs::core::horizon
