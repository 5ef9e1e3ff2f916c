#pragma once

#include <string>

#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/sensors/plausibility.hpp"

namespace dvs::core {

// A lens for its frame: the principal point inside it, and its radial map increasing from the
// centre out to the farthest corner (a polynomial that folds inside the frame maps two rays to one
// pixel: fx = 1e-9, k1 = -5 or 1e10 from another lens). A pinhole's focal length as a field of
// view (check_focal_length).
void check_lens_over_frame(const LensModel& lens, const std::string& what);

}  // namespace dvs::core
