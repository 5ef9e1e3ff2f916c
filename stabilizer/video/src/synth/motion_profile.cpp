#include "dvs/video/synth/motion_profile.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "dvs/core/smoothing/pose_path.hpp"

namespace dvs::video::synth {

namespace {
MotionBand band(double lo, double hi, double x, double y, double z) {
  return {lo, hi, {x, y, z}, 8};
}
// Translation band, RMS in millimetres per axis.
TranslationBand shift(double lo, double hi, double x_mm, double y_mm, double z_mm) {
  return {lo, hi, {x_mm * 1e-3, y_mm * 1e-3, z_mm * 1e-3}, 8};
}

void walking_rotation(MotionProfile& p) {
  p.intended = {band(0.02, 0.15, 1.0, 3.0, 0.3)};
  p.shake = {band(1.6, 2.2, 1.0, 0.5, 0.8), band(3.5, 4.5, 0.3, 0.2, 0.3),
             band(8.0, 12.0, 0.05, 0.05, 0.03)};
}
void walking_translation(MotionProfile& p) {
  p.intended_translation = {shift(0.02, 0.15, 30.0, 10.0, 30.0)};
  p.shake_translation = {shift(1.6, 2.2, 4.0, 8.0, 4.0), shift(3.5, 4.5, 1.0, 2.0, 1.0)};
}
}  // namespace

std::vector<std::string> motion_profile_names() {
  return {"still", "walking", "running", "panning", "driving", "parallax"};
}

MotionProfile motion_profile(const std::string& name) {
  MotionProfile p;
  p.name = name;
  if (name == "still") {
    p.intended = {band(0.02, 0.1, 0.3, 0.3, 0.1)};
    p.shake = {band(0.3, 2.0, 0.25, 0.25, 0.15), band(8.0, 12.0, 0.03, 0.03, 0.02)};
    p.intended_translation = {shift(0.02, 0.1, 5.0, 5.0, 5.0)};
    p.shake_translation = {shift(0.3, 2.0, 2.0, 2.0, 2.0)};
  } else if (name == "walking") {
    walking_rotation(p);
    walking_translation(p);
  } else if (name == "parallax") {
    // Walking past a board 2.5 m away, approaching it at 4 cm/s: the translation moves the
    // board against the distant scene by a few pixels at 1080p (PROFILES.md).
    walking_rotation(p);
    walking_translation(p);
    p.velocity_m_s = {0.0, 0.0, 0.04};
    p.translation_scale = 1.0;
    p.near_depth_m = 2.5;
  } else if (name == "running") {
    p.intended = {band(0.02, 0.15, 1.5, 4.0, 0.5)};
    p.shake = {band(2.5, 3.2, 2.5, 1.2, 2.0), band(5.0, 7.0, 0.8, 0.6, 0.8),
               band(10.0, 20.0, 0.2, 0.2, 0.15)};
    p.intended_translation = {shift(0.02, 0.15, 40.0, 15.0, 40.0)};
    p.shake_translation = {shift(2.5, 3.2, 8.0, 15.0, 8.0), shift(5.0, 7.0, 2.0, 4.0, 2.0)};
  } else if (name == "panning") {
    p.intended = {band(0.02, 0.1, 0.5, 0.5, 0.2)};
    p.pan_amplitude_deg = 20.0;
    p.pan_period_s = 8.0;
    p.shake = {band(0.5, 2.0, 0.4, 0.6, 0.2), band(8.0, 12.0, 0.05, 0.05, 0.03)};
    p.intended_translation = {shift(0.02, 0.1, 10.0, 5.0, 10.0)};
    p.shake_translation = {shift(0.5, 2.0, 2.0, 2.0, 2.0)};
  } else if (name == "driving") {
    p.intended = {band(0.03, 0.1, 0.5, 6.0, 0.3)};
    p.shake = {band(1.0, 4.0, 0.5, 0.2, 0.3), band(8.0, 15.0, 0.3, 0.15, 0.2),
               band(15.0, 30.0, 0.1, 0.05, 0.08)};
    p.intended_translation = {shift(0.03, 0.1, 20.0, 10.0, 20.0)};
    p.shake_translation = {shift(1.0, 4.0, 2.0, 5.0, 2.0), shift(8.0, 15.0, 0.5, 1.0, 0.5)};
  } else {
    throw std::invalid_argument(
        "unknown motion profile '" + name +
        "' (expected still, walking, running, panning, driving or parallax)");
  }
  return p;
}

CameraMotion::CameraMotion(const MotionProfile& profile, std::uint64_t seed,
                           double translation_scale) {
  if (!(translation_scale >= 0.0) || !std::isfinite(translation_scale)) {
    throw std::invalid_argument("translation scale must be a finite number >= 0, got " +
                                std::to_string(translation_scale));
  }
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr double kDeg = M_PI / 180.0;
  auto realize = [&](std::mt19937_64& rng, double f_lo, double f_hi, int count,
                     const Eigen::Vector3d& rms, std::vector<Sinusoid>& out) {
    if (count < 1 || f_hi < f_lo || f_lo < 0.0) {
      throw std::invalid_argument("motion band needs 0 <= f_lo <= f_hi and count >= 1");
    }
    // count sinusoids of amplitude a have an RMS of a sqrt(count / 2).
    const double scale = std::sqrt(2.0 / count);
    for (int axis = 0; axis < 3; ++axis) {
      for (int i = 0; i < count; ++i) {
        const double f = f_lo + (f_hi - f_lo) * unit(rng);
        out.push_back({axis, rms[axis] * scale, 2.0 * M_PI * f, 2.0 * M_PI * unit(rng)});
      }
    }
  };
  std::mt19937_64 rng(seed);
  for (const auto& b : profile.intended)
    realize(rng, b.f_lo_hz, b.f_hi_hz, b.count, b.rms_deg * kDeg, intended_);
  for (const auto& b : profile.shake)
    realize(rng, b.f_lo_hz, b.f_hi_hz, b.count, b.rms_deg * kDeg, shake_);
  // A second stream: adding translation leaves every rotation draw of the seed as it was.
  std::mt19937_64 translation_rng(seed ^ 0x51ed27a3c2b4f6d1ULL);
  for (const auto* bands : {&profile.intended_translation, &profile.shake_translation}) {
    for (const auto& b : *bands)
      realize(translation_rng, b.f_lo_hz, b.f_hi_hz, b.count, b.rms_m * translation_scale,
              translation_);
  }
  velocity_m_s_ = profile.velocity_m_s * translation_scale;
  pan_amplitude_rad_ = profile.pan_amplitude_deg * kDeg;
  pan_omega_ = profile.pan_period_s > 0.0 ? 2.0 * M_PI / profile.pan_period_s : 0.0;
}

Eigen::Vector3d CameraMotion::evaluate(const std::vector<Sinusoid>& s, double t_s) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (const auto& c : s) {
    v[c.axis] += c.amplitude * std::sin(c.omega * t_s + c.phase);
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

Eigen::Vector3d CameraMotion::translation(double t_s) const {
  return evaluate(translation_, t_s) + velocity_m_s_ * t_s;
}

core::Quat CameraMotion::real(double t_s) const {
  return core::normalized(core::smoothing::rotation_exp(shake(t_s)) * intended(t_s));
}

}  // namespace dvs::video::synth
