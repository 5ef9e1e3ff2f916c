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

struct MotionProfile {
  std::string name;
  std::vector<MotionBand> intended;  // the smooth path the operator meant
  std::vector<MotionBand> shake;     // what a stabilizer should remove
  // An intended sweep about y (pan): amplitude (deg) of a sinusoid of the given period, on top of
  // the intended bands.
  double pan_amplitude_deg = 0.0;
  double pan_period_s = 0.0;
};

// "still", "walking", "running", "panning", "driving". Throws std::invalid_argument otherwise.
MotionProfile motion_profile(const std::string& name);
std::vector<std::string> motion_profile_names();

// A realization of a profile: deterministic from the seed.
class CameraMotion {
 public:
  CameraMotion(const MotionProfile& profile, std::uint64_t seed);

  // World->camera orientation of the smooth intended path at time t (seconds from 0).
  core::Quat intended(double t_s) const;
  // The shake on top of it, as a camera-frame rotation vector (radians).
  Eigen::Vector3d shake(double t_s) const;
  // The real camera: exp(shake) ⊗ intended.
  core::Quat real(double t_s) const;

 private:
  struct Sinusoid {
    int axis;
    double amplitude_rad;
    double omega;  // rad/s
    double phase;
  };
  static Eigen::Vector3d evaluate(const std::vector<Sinusoid>& s, double t_s);

  std::vector<Sinusoid> intended_;
  std::vector<Sinusoid> shake_;
  double pan_amplitude_rad_ = 0.0;
  double pan_omega_ = 0.0;
};

}  // namespace dvs::video::synth
