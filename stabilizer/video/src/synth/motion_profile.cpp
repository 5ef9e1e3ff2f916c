#include "dvs/video/synth/motion_profile.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "dvs/core/smoothing/pose_path.hpp"

namespace dvs::video::synth {

namespace {
MotionBand band(double lo, double hi, double x, double y, double z) {
  return {lo, hi, {x, y, z}, 8};
}
}  // namespace

std::vector<std::string> motion_profile_names() {
  return {"still", "walking", "running", "panning", "driving"};
}

MotionProfile motion_profile(const std::string& name) {
  MotionProfile p;
  p.name = name;
  if (name == "still") {
    p.intended = {band(0.02, 0.1, 0.3, 0.3, 0.1)};
    p.shake = {band(0.3, 2.0, 0.25, 0.25, 0.15), band(8.0, 12.0, 0.03, 0.03, 0.02)};
  } else if (name == "walking") {
    p.intended = {band(0.02, 0.15, 1.0, 3.0, 0.3)};
    p.shake = {band(1.6, 2.2, 1.0, 0.5, 0.8), band(3.5, 4.5, 0.3, 0.2, 0.3),
               band(8.0, 12.0, 0.05, 0.05, 0.03)};
  } else if (name == "running") {
    p.intended = {band(0.02, 0.15, 1.5, 4.0, 0.5)};
    p.shake = {band(2.5, 3.2, 2.5, 1.2, 2.0), band(5.0, 7.0, 0.8, 0.6, 0.8),
               band(10.0, 20.0, 0.2, 0.2, 0.15)};
  } else if (name == "panning") {
    p.intended = {band(0.02, 0.1, 0.5, 0.5, 0.2)};
    p.pan_amplitude_deg = 20.0;
    p.pan_period_s = 8.0;
    p.shake = {band(0.5, 2.0, 0.4, 0.6, 0.2), band(8.0, 12.0, 0.05, 0.05, 0.03)};
  } else if (name == "driving") {
    p.intended = {band(0.03, 0.1, 0.5, 6.0, 0.3)};
    p.shake = {band(1.0, 4.0, 0.5, 0.2, 0.3), band(8.0, 15.0, 0.3, 0.15, 0.2),
               band(15.0, 30.0, 0.1, 0.05, 0.08)};
  } else {
    throw std::invalid_argument("unknown motion profile '" + name +
                                "' (expected still, walking, running, panning or driving)");
  }
  return p;
}

CameraMotion::CameraMotion(const MotionProfile& profile, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr double kDeg = M_PI / 180.0;
  auto realize = [&](const std::vector<MotionBand>& bands, std::vector<Sinusoid>& out) {
    for (const auto& b : bands) {
      if (b.count < 1 || b.f_hi_hz < b.f_lo_hz || b.f_lo_hz < 0.0) {
        throw std::invalid_argument("motion band needs 0 <= f_lo <= f_hi and count >= 1");
      }
      // count sinusoids of amplitude a have an RMS of a sqrt(count / 2).
      const double scale = std::sqrt(2.0 / b.count);
      for (int axis = 0; axis < 3; ++axis) {
        for (int i = 0; i < b.count; ++i) {
          const double f = b.f_lo_hz + (b.f_hi_hz - b.f_lo_hz) * unit(rng);
          out.push_back(
              {axis, b.rms_deg[axis] * kDeg * scale, 2.0 * M_PI * f, 2.0 * M_PI * unit(rng)});
        }
      }
    }
  };
  realize(profile.intended, intended_);
  realize(profile.shake, shake_);
  pan_amplitude_rad_ = profile.pan_amplitude_deg * kDeg;
  pan_omega_ = profile.pan_period_s > 0.0 ? 2.0 * M_PI / profile.pan_period_s : 0.0;
}

Eigen::Vector3d CameraMotion::evaluate(const std::vector<Sinusoid>& s, double t_s) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (const auto& c : s) {
    v[c.axis] += c.amplitude_rad * std::sin(c.omega * t_s + c.phase);
  }
  return v;
}

core::Quat CameraMotion::intended(double t_s) const {
  Eigen::Vector3d v = evaluate(intended_, t_s);
  v.y() += pan_amplitude_rad_ * std::sin(pan_omega_ * t_s);
  return core::smoothing::rotation_exp(v);
}

Eigen::Vector3d CameraMotion::shake(double t_s) const {
  return evaluate(shake_, t_s);
}

core::Quat CameraMotion::real(double t_s) const {
  return core::normalized(core::smoothing::rotation_exp(shake(t_s)) * intended(t_s));
}

}  // namespace dvs::video::synth
