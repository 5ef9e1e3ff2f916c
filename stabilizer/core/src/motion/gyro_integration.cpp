#include "dvs/core/motion/gyro_integration.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dvs::core {
namespace {

void check_finite(const GyroSample& s, const char* where) {
  if (!std::isfinite(s.omega.x()) || !std::isfinite(s.omega.y()) || !std::isfinite(s.omega.z())) {
    throw std::invalid_argument(
        std::string(where) + ": non-finite angular rate at t = " + std::to_string(s.t_ns) + " ns");
  }
}

}  // namespace

Quat integrate_step(const Quat& q, const Eigen::Vector3d& omega, double dt_s) {
  const double rate = omega.norm();
  const double theta = rate * dt_s;
  if (rate == 0.0 || theta == 0.0) {
    return q;
  }
  const double s = std::sin(0.5 * theta) / rate;
  // The camera's own turn is Δq = (sin(θ/2)·ω̂, cos(θ/2)); the world seen from the camera turns
  // the other way, so the world→camera orientation takes the conjugate.
  const Quat dq_conj{-omega.x() * s, -omega.y() * s, -omega.z() * s, std::cos(0.5 * theta)};
  return normalized(dq_conj * q);
}

TimedQuat GyroIntegrator::push(const GyroSample& sample) {
  check_finite(sample, "GyroIntegrator");
  if (!started_) {
    started_ = true;
    last_ = {sample.t_ns, initial_};
    return last_;
  }
  if (sample.t_ns <= last_.t_ns) {
    throw std::invalid_argument("GyroIntegrator: time " + std::to_string(sample.t_ns) +
                                " ns does not increase past " + std::to_string(last_.t_ns) + " ns");
  }
  const double dt_s = static_cast<double>(sample.t_ns - last_.t_ns) * 1e-9;
  last_ = {sample.t_ns, integrate_step(last_.q, sample.omega, dt_s)};
  return last_;
}

void GyroIntegrator::reset(const Quat& initial) {
  initial_ = initial;
  started_ = false;
  last_ = {};
}

std::vector<TimedQuat> integrate_gyro(std::span<const GyroSample> samples, const Quat& initial) {
  std::vector<TimedQuat> out;
  out.reserve(samples.size());
  GyroIntegrator integrator(initial);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    try {
      out.push_back(integrator.push(samples[i]));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("integrate_gyro: sample " + std::to_string(i) + ": " + e.what());
    }
  }
  return out;
}

}  // namespace dvs::core
