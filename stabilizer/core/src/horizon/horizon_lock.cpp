#include "dvs/core/horizon/horizon_lock.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dvs::core::horizon {

namespace {

double wrap_angle(double a) {
  return std::remainder(a, 2.0 * M_PI);
}

// The largest s in [0, 1] with roll_by(v, s·delta) inside `fraction` of the crop's room at `real`.
double fitting_strength(const Quat& v, double delta, const Quat& real,
                        const smoothing::CropLimit& crop, double fraction) {
  if (crop.fits(roll_by(v, delta), real, fraction)) {
    return 1.0;
  }
  if (!crop.fits(v, real, fraction)) {
    return 0.0;
  }
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (crop.fits(roll_by(v, mid * delta), real, fraction) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

void HorizonLockOptions::validate() const {
  gravity.validate();
  if (!std::isfinite(roll_rad) || std::abs(roll_rad) > M_PI) {
    throw std::invalid_argument("horizon lock: the roll must be within +-180 degrees");
  }
  if (!(margin_fraction > 0.0 && margin_fraction <= 1.0)) {
    throw std::invalid_argument("horizon lock: the margin fraction must be in (0, 1]");
  }
  if (!(strength_rate_per_s > 0.0) || !(min_tilt_sin >= 0.0 && min_tilt_sin < 0.5)) {
    throw std::invalid_argument(
        "horizon lock: need a positive strength rate and a minimum tilt in [0, 0.5)");
  }
}

HorizonLock::HorizonLock(const HorizonLockOptions& options) : options_(options) {
  options_.validate();
}

HorizonLockResult HorizonLock::apply(const Quat& v, TimeNs t, const Quat& real_now,
                                     std::span<const Quat> real_future,
                                     std::span<const double> future_dt_s,
                                     const smoothing::CropLimit& crop,
                                     const GravityEstimator& gravity) {
  if (real_future.size() != future_dt_s.size()) {
    throw std::invalid_argument("horizon lock: future poses and their times differ in number");
  }
  HorizonLockResult r;
  r.virtual_pose = v;
  const auto up = gravity.up_world();
  if (!up) {
    return r;
  }
  r.gravity_known = true;
  double tilt = 0.0;
  const double roll = camera_roll(v, *up, &tilt);
  const double fade =
      options_.min_tilt_sin > 0.0
          ? std::clamp((tilt - options_.min_tilt_sin) / options_.min_tilt_sin, 0.0, 1.0)
          : 1.0;
  r.needed_rad = wrap_angle(options_.roll_rad - roll) * fade;

  double strength = 1.0;
  if (crop.active()) {
    const double f = options_.margin_fraction;
    strength = fitting_strength(v, r.needed_rad, real_now, crop, f);
    for (std::size_t j = 0; j < real_future.size(); ++j) {
      const double later = fitting_strength(v, r.needed_rad, real_future[j], crop, f);
      strength = std::min(strength, later + options_.strength_rate_per_s * future_dt_s[j]);
    }
  }
  if (strength_ && last_t_) {
    const double dt = std::max(0.0, static_cast<double>(t - *last_t_) * 1e-9);
    // Rising is rate-limited; falling is already prepared by the look-ahead term above, and when
    // that could not see it coming the crop limit wins at once.
    strength = std::min(strength, *strength_ + options_.strength_rate_per_s * dt);
  }
  strength = std::clamp(strength, 0.0, 1.0);
  strength_ = strength;
  last_t_ = t;
  r.strength = strength;
  r.virtual_pose = roll_by(v, strength * r.needed_rad);
  r.roll_rad = camera_roll(r.virtual_pose, *up);
  return r;
}

}  // namespace dvs::core::horizon
