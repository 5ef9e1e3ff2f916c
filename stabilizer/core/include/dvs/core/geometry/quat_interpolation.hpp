#pragma once

#include "dvs/core/quaternion.hpp"

namespace dvs::core {

// Interpolation between two unit quaternions along the shortest arc: when a·b < 0 the second
// endpoint is negated first (q and −q are the same rotation). u = 0 gives a, u = 1 gives ±b;
// u outside [0, 1] extrapolates along the same great circle (slerp) or line (nlerp).

// Spherical linear interpolation: constant angular speed. Falls back to nlerp when the two
// rotations are closer than 1e-6 rad, where the sin(θ) divisor loses precision.
Quat slerp(const Quat& a, const Quat& b, double u);

// Normalized linear interpolation: cheaper; its rotation deviates from slerp's by at most about
// θ³/240 rad between rotations θ rad apart (0.00024° at θ = 0.1 rad); exact at u = 0, 1/2, 1.
Quat nlerp(const Quat& a, const Quat& b, double u);

}  // namespace dvs::core
