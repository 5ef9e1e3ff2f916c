#include "dvs/core/horizon/gravity_estimator.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dvs::core::horizon {

namespace {
// A gap longer than this (s) is not integrated as one step: the loop would overshoot.
constexpr double kMaxStepS = 0.1;

Eigen::Vector3d rotate(const Eigen::Vector3d& v, const Eigen::Vector3d& rotation_vector) {
  const double angle = rotation_vector.norm();
  if (angle < 1e-15) {
    return v;
  }
  return Eigen::AngleAxisd(angle, rotation_vector / angle) * v;
}
}  // namespace

void GravityFilterOptions::validate() const {
  if (!(time_constant_s > 0.0) || !std::isfinite(time_constant_s) ||
      !(max_magnitude_deviation > 0.0)) {
    throw std::invalid_argument(
        "gravity filter: the time constant and the magnitude tolerance must be positive, got " +
        std::to_string(time_constant_s) + " s and " + std::to_string(max_magnitude_deviation));
  }
}

GravityEstimator::GravityEstimator(const GravityFilterOptions& options) : options_(options) {
  options_.validate();
}

void GravityEstimator::push(const AccelSample& sample, const Quat& world_to_camera) {
  const double magnitude = sample.a.norm();
  if (!sample.a.allFinite() || !(magnitude > 0.0)) {
    ++skipped_;
    return;
  }
  if (last_t_ && sample.t_ns <= *last_t_) {
    ++skipped_;
    return;
  }
  const Eigen::Vector3d m =
      to_rotation_matrix(world_to_camera).transpose() * (sample.a / magnitude);
  if (!up_) {
    up_ = m;
    first_t_ = last_t_ = sample.t_ns;
    mean_magnitude_ = magnitude;
    ++used_;
    return;
  }
  const double dt = std::min(static_cast<double>(sample.t_ns - *last_t_) * 1e-9, kMaxStepS);
  last_t_ = sample.t_ns;
  const double elapsed = static_cast<double>(sample.t_ns - *first_t_) * 1e-9;
  // The running mean magnitude, over about 4 tau.
  const double alpha = std::min(1.0, dt / (4.0 * options_.time_constant_s) + 1.0 / (used_ + 1.0));
  const bool plausible =
      std::abs(magnitude / mean_magnitude_ - 1.0) <= options_.max_magnitude_deviation;
  mean_magnitude_ += alpha * (magnitude - mean_magnitude_);
  if (!plausible) {
    ++skipped_;
    // Still carry the learnt drift over the gap.
    up_ = rotate(*up_, drift_ * dt).normalized();
    return;
  }
  const double kp = std::max(1.0 / options_.time_constant_s, 1.0 / std::max(elapsed, dt));
  const double ki = 0.25 / (options_.time_constant_s * options_.time_constant_s);
  const Eigen::Vector3d e = up_->cross(m);
  // The integral term starts once the fast start is over (it would learn the start's big errors).
  if (elapsed > options_.time_constant_s) {
    drift_ += ki * e * dt;
  }
  up_ = rotate(*up_, (kp * e + drift_) * dt).normalized();
  ++used_;
}

double camera_roll(const Quat& q, const Eigen::Vector3d& up_world, double* tilt_sin) {
  const Eigen::Vector3d u = to_rotation_matrix(q) * up_world.normalized();
  const double s = std::hypot(u.x(), u.y());
  if (tilt_sin) {
    *tilt_sin = s;
  }
  if (s < 1e-12) {
    return 0.0;
  }
  return std::atan2(u.x(), -u.y());
}

Quat roll_by(const Quat& q, double delta) {
  return normalized(Quat::from_axis_angle(Eigen::Vector3d::UnitZ(), delta) * q);
}

}  // namespace dvs::core::horizon
