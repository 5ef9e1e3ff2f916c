#pragma once

// The lenses the lens tests share: an action camera's fisheye and a phone's radial-tangential
// main camera (invented but realistic coefficients).
#include "dvs/core/lens/lens_model.hpp"

namespace dvs::core::test {

inline const Intrinsics kActionFrame{600.0, 598.0, 642.0, 357.0, 1280, 720};

inline LensModel action_fisheye() {
  return LensModel::fisheye(kActionFrame, {0.052, -0.031, 0.012, -0.0021});
}

inline LensModel phone_standard() {
  return LensModel::radial_tangential({1000.0, 1002.0, 640.0, 362.0, 1280, 720},
                                      {0.095, -0.21, 0.0007, -0.0004, 0.12});
}

}  // namespace dvs::core::test
