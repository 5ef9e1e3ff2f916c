#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "dvs/core/quaternion.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::video::synth {

// A band of camera shake or intended motion: `count` sinusoids with frequencies drawn uniformly
// in [f_lo, f_hi] Hz and random phases, scaled so that the band's RMS angle about each axis
// (x tilt, y pan, z roll) is rms_deg. The numbers of each profile are in
// tools/dvs_synth/PROFILES.md.
struct MotionBand {
  double f_lo_hz = 0.0;
  double f_hi_hz = 0.0;
  Eigen::Vector3d rms_deg = Eigen::Vector3d::Zero();
  int count = 8;
};

// A band of camera translation: like MotionBand, with the RMS displacement along each world axis
// (x right, y down, z forward) in metres.
struct TranslationBand {
  double f_lo_hz = 0.0;
  double f_hi_hz = 0.0;
  Eigen::Vector3d rms_m = Eigen::Vector3d::Zero();
  int count = 8;
};

struct MotionProfile {
  std::string name;
  std::vector<MotionBand> intended;  // the smooth path the operator meant
  std::vector<MotionBand> shake;     // what a stabilizer should remove
  // An intended sweep about y (pan): amplitude (deg) of a sinusoid of the given period, on top of
  // the intended bands.
  double pan_amplitude_deg = 0.0;
  double pan_period_s = 0.0;
  // Camera translation (metres): the intended drift plus the shake, and a constant intended
  // velocity (m/s). Only rendered when a near plane is present; scaled by translation_scale.
  std::vector<TranslationBand> intended_translation;
  std::vector<TranslationBand> shake_translation;
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  double translation_scale = 0.0;  // the profile's default for --translation-scale
  double near_depth_m = 0.0;       // the profile's default near-plane depth; 0 = no near plane
};

// "still", "walking", "running", "panning", "driving", "parallax". Throws std::invalid_argument
// otherwise.
MotionProfile motion_profile(const std::string& name);
std::vector<std::string> motion_profile_names();

// A realization of a profile: deterministic from the seed.
class CameraMotion {
 public:
  // translation_scale multiplies the whole translation (0 = a camera that only rotates). The
  // translation draws use their own generator, so the rotation of a seed does not depend on it.
  CameraMotion(const MotionProfile& profile, std::uint64_t seed, double translation_scale = 0.0);

  // World->camera orientation of the smooth intended path at time t (seconds from 0).
  core::Quat intended(double t_s) const;
  // The shake on top of it, as a camera-frame rotation vector (radians).
  Eigen::Vector3d shake(double t_s) const;
  // The real camera: exp(shake) ⊗ intended.
  core::Quat real(double t_s) const;
  // The real camera centre in the motion's world frame (metres): intended + shake translation.
  Eigen::Vector3d translation(double t_s) const;

 private:
  struct Sinusoid {
    int axis;
    double amplitude;  // radians (rotation) or metres (translation)
    double omega;      // rad/s
    double phase;
  };
  static Eigen::Vector3d evaluate(const std::vector<Sinusoid>& s, double t_s);

  std::vector<Sinusoid> intended_;
  std::vector<Sinusoid> shake_;
  double pan_amplitude_rad_ = 0.0;
  double pan_omega_ = 0.0;
  std::vector<Sinusoid> translation_;  // amplitudes in metres, already scaled
  Eigen::Vector3d velocity_m_s_ = Eigen::Vector3d::Zero();
};

}  // namespace dvs::video::synth
