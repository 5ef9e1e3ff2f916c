#pragma once

#include <span>
#include <vector>

#include "dvs/core/motion/pose_lookup.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

// Gyro → orientation, docs/architecture.md §4.1, in double precision.
//
// Convention: ω_i is the camera's physical body rate, right-handed, in the camera frame (x right,
// y down, z forward): +ω_y pans right and the scene moves left in the image. It applies over the
// interval BEFORE sample i, (t_{i−1}, t_i]:
//   θ = |ω_i|·(t_i − t_{i−1}),  Δq = (sin(θ/2)·ω̂_i, cos(θ/2)),  q_i = normalize(Δq* ⊗ q_{i−1}),
// with q world→camera: the camera turns by Δq, so the world, seen from it, turns by Δq*.
// The first sample only starts the clock: q_0 = the initial orientation (identity by default)
// at t_0 and ω_0 is not used. Timestamps must increase strictly.
//
// Every reader converts its device's axes to these physical rates; nothing downstream flips a
// sign. tests/core/motion/gyro_physics_test.cpp checks the sign against a projected world point.
class GyroIntegrator {
 public:
  explicit GyroIntegrator(const Quat& initial = Quat::identity()) : initial_(initial) {}

  // Integrates one sample and returns the orientation at its time. Throws std::invalid_argument
  // when t_ns does not increase or ω is not finite.
  TimedQuat push(const GyroSample& sample);

  bool started() const { return started_; }
  const TimedQuat& last() const { return last_; }
  void reset(const Quat& initial = Quat::identity());

 private:
  Quat initial_;
  TimedQuat last_;
  bool started_ = false;
};

// One integration step on its own: Δq(ω, dt)* ⊗ q, normalized. dt in seconds.
Quat integrate_step(const Quat& q, const Eigen::Vector3d& omega, double dt_s);

// The orientation at every gyro sample (same length as `samples`, q_0 = initial).
// Throws std::invalid_argument naming the sample index on non-increasing time or non-finite ω.
std::vector<TimedQuat> integrate_gyro(std::span<const GyroSample> samples,
                                      const Quat& initial = Quat::identity());

}  // namespace dvs::core
