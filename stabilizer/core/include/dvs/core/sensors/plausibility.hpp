#pragma once

#include <Eigen/Core>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

// Physical plausibility of a recording's numbers, each judged against the video it describes and
// checked once, before any work, by every reader (open_recording, the lens profile, the sync):
// a number that passes its parser's syntax can still describe no camera (a focal length of
// 1e-9 px, a readout longer than the frame), and would otherwise give garbage with exit status 0.
// Each check throws ImplausibleValue whose message names `what` (the file and field, or the
// option), the value, the limit and why the limit holds.
class ImplausibleValue : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A camera's horizontal field of view lies within these (1 degree: a long telephoto; 179: past
// the widest fisheye a pinhole focal length can stand for).
inline constexpr double kMinFieldOfViewDeg = 1.0;
inline constexpr double kMaxFieldOfViewDeg = 179.0;
// Full-scale ranges of the MEMS gyros in phones and action cameras top out at +-4000 deg/s; a
// rate above that was not measured by one (a wrong scale, or not rad/s at all).
inline constexpr double kMaxGyroRateRadS = 4000.0 * 3.14159265358979323846 / 180.0;
// A median rate above this over a whole log (57 deg/s, a never-ending fast pan) is what deg/s
// read as rad/s look like: warned about, not refused.
inline constexpr double kDegreesLikeMedianRadS = 1.0;
// The aspect ratio of intrinsics calibrated at another size may differ from the video's by this
// much (rounding of the sizes) before they would be stretched anisotropically.
inline constexpr double kAspectTolerance = 0.01;

// A value as every plausibility message shows it (6 significant digits), so the sensors' and the
// lens's checks word their numbers alike.
std::string plausibility_number(double v);

// The horizontal field of view, in degrees, of a pinhole focal length fx on a frame `width` wide.
double horizontal_fov_deg(double fx, int width);

// A focal length as a horizontal field of view within [kMinFieldOfViewDeg, kMaxFieldOfViewDeg]
// on a frame `width` pixels wide.
void check_focal_length(double focal_px, int width, const std::string& what);
// A field of view given directly (--camera-fov-deg).
void check_field_of_view(double fov_deg, const std::string& what);
// Intrinsics for a w x h frame: both focal lengths plausible, fy within a factor 2 of fx (square
// pixels, give or take a lens's squeeze), the principal point inside the frame.
void check_intrinsics(const Intrinsics& k, int width, int height, const std::string& what);
// Intrinsics calibrated at k.width x k.height applied to a video of width x height: the aspect
// ratios must agree (within kAspectTolerance), else scaling would stretch them anisotropically.
void check_same_aspect(const Intrinsics& k, int width, int height, const std::string& what);

// The median interval between consecutive frame starts; nullopt for fewer than two frames.
std::optional<TimeNs> median_frame_period(const std::vector<FrameTiming>& frames);
// A rolling-shutter readout of at most one frame period: a sensor reads every row of a frame
// before it starts the next one.
void check_readout(TimeNs readout_ns, TimeNs frame_period_ns, const std::string& what);

// Every rate within kMaxGyroRateRadS (refused otherwise, naming the sample); returns a warning
// when the median rate looks like deg/s read as rad/s.
std::optional<std::string> check_gyro_rates(const std::vector<GyroSample>& gyro,
                                            const std::string& what);

// Orthonormal with determinant +1 (NaN fails): a reflection means the rates have the wrong sign
// convention, which no physical gyro has.
bool is_proper_rotation(const Eigen::Matrix3d& m);

}  // namespace dvs::core
