#include "dvs/core/sensors/plausibility.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace dvs::core {
std::string plausibility_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

namespace {

std::string num(double v) {
  return plausibility_number(v);
}

}  // namespace

double horizontal_fov_deg(double fx, int width) {
  return 2.0 * std::atan(0.5 * width / fx) * 180.0 / std::numbers::pi;
}

void check_field_of_view(double fov_deg, const std::string& what) {
  if (!(fov_deg >= kMinFieldOfViewDeg && fov_deg <= kMaxFieldOfViewDeg)) {
    throw ImplausibleValue(what + ": a horizontal field of view of " + num(fov_deg) +
                           " deg; expected " + num(kMinFieldOfViewDeg) + " to " +
                           num(kMaxFieldOfViewDeg) +
                           " deg (no camera sees less, and a pinhole cannot see 180)");
  }
}

void check_focal_length(double focal_px, int width, const std::string& what) {
  if (!(focal_px > 0.0) || !std::isfinite(focal_px)) {
    throw ImplausibleValue(what + ": a focal length of " + num(focal_px) +
                           " px; expected a positive number");
  }
  const double fov = horizontal_fov_deg(focal_px, width);
  if (!(fov >= kMinFieldOfViewDeg && fov <= kMaxFieldOfViewDeg)) {
    const double lo = 0.5 * width / std::tan(0.5 * kMaxFieldOfViewDeg * std::numbers::pi / 180.0);
    const double hi = 0.5 * width / std::tan(0.5 * kMinFieldOfViewDeg * std::numbers::pi / 180.0);
    throw ImplausibleValue(what + ": a focal length of " + num(focal_px) + " px is a " + num(fov) +
                           " deg horizontal field of view on the " + std::to_string(width) +
                           "-px-wide video; expected " + num(kMinFieldOfViewDeg) + " to " +
                           num(kMaxFieldOfViewDeg) + " deg, i.e. " + num(lo) + " to " + num(hi) +
                           " px at this width (no camera's lens lies outside)");
  }
}

void check_intrinsics(const Intrinsics& k, int width, int height, const std::string& what) {
  check_focal_length(k.fx, width, what + " fx");
  if (!(k.fy > 0.0) || !(k.fy / k.fx >= 0.5 && k.fy / k.fx <= 2.0)) {
    throw ImplausibleValue(what + ": fy " + num(k.fy) + " px for fx " + num(k.fx) +
                           " px; expected fy within a factor 2 of fx (pixels are square, give "
                           "or take a lens's squeeze)");
  }
  if (!(k.cx >= 0.0 && k.cx <= width && k.cy >= 0.0 && k.cy <= height)) {
    throw ImplausibleValue(what + ": principal point (" + num(k.cx) + ", " + num(k.cy) +
                           ") px; expected inside the " + std::to_string(width) + "x" +
                           std::to_string(height) +
                           " frame (the optical axis meets the sensor; it is near the centre)");
  }
}

void check_same_aspect(const Intrinsics& k, int width, int height, const std::string& what) {
  if (width <= 0 || height <= 0 || k.width <= 0 || k.height <= 0) {
    return;
  }
  const double a = static_cast<double>(k.width) / k.height;
  const double b = static_cast<double>(width) / height;
  if (!(std::abs(a / b - 1.0) <= kAspectTolerance)) {
    throw ImplausibleValue(
        what + ": intrinsics for a " + std::to_string(k.width) + "x" + std::to_string(k.height) +
        " frame (aspect " + num(a) + ") on a " + std::to_string(width) + "x" +
        std::to_string(height) + " video (aspect " + num(b) +
        "); expected the same aspect ratio within " + num(100.0 * kAspectTolerance) +
        "% (another aspect is a crop or another sensor mode: scaling would stretch the lens "
        "anisotropically; calibrate at this mode)");
  }
}

std::optional<TimeNs> median_frame_period(const std::vector<FrameTiming>& frames) {
  if (frames.size() < 2) {
    return std::nullopt;
  }
  std::vector<TimeNs> d;
  d.reserve(frames.size() - 1);
  for (std::size_t i = 1; i < frames.size(); ++i) {
    d.push_back(frames[i].t_start_ns - frames[i - 1].t_start_ns);
  }
  const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

void check_readout(TimeNs readout_ns, TimeNs frame_period_ns, const std::string& what) {
  const TimeNs r = readout_ns < 0 ? -readout_ns : readout_ns;
  if (frame_period_ns > 0 && r > frame_period_ns) {
    throw ImplausibleValue(what + ": a readout of " + num(static_cast<double>(r) / 1e6) +
                           " ms with frames " + num(static_cast<double>(frame_period_ns) / 1e6) +
                           " ms apart (" + num(1e9 / static_cast<double>(frame_period_ns)) +
                           " fps); expected at most one frame period (a rolling shutter reads "
                           "every row of a frame before the next frame starts)");
  }
}

std::optional<std::string> check_gyro_rates(const std::vector<GyroSample>& gyro,
                                            const std::string& what) {
  std::vector<double> norms;
  norms.reserve(gyro.size());
  for (std::size_t i = 0; i < gyro.size(); ++i) {
    const double n = gyro[i].omega.norm();
    if (!(n <= kMaxGyroRateRadS)) {
      throw ImplausibleValue(
          what + ": gyro sample " + std::to_string(i) + " (t " + std::to_string(gyro[i].t_ns) +
          " ns) turns at " + num(n) + " rad/s (" + num(n * 180.0 / std::numbers::pi) +
          " deg/s); expected at most " + num(kMaxGyroRateRadS) +
          " rad/s (4000 deg/s, the widest range of a camera's gyro): check the log's scale (a "
          ".gcsv's gscale must turn its numbers into rad/s)");
    }
    norms.push_back(n);
  }
  if (norms.empty()) {
    return std::nullopt;
  }
  const auto mid = norms.begin() + static_cast<std::ptrdiff_t>(norms.size() / 2);
  std::nth_element(norms.begin(), mid, norms.end());
  if (*mid > kDegreesLikeMedianRadS) {
    return what + ": the median gyro rate is " + num(*mid) + " rad/s (" +
           num(*mid * 180.0 / std::numbers::pi) +
           " deg/s) over the whole log, more than a camera turns for long; these look like deg/s "
           "read as rad/s (a .gcsv needs gscale,0.0174533 for deg/s)";
  }
  return std::nullopt;
}

bool is_proper_rotation(const Eigen::Matrix3d& m) {
  const double orthogonality = (m * m.transpose() - Eigen::Matrix3d::Identity()).norm();
  return orthogonality <= 1e-6 && m.determinant() > 0.0;  // NaN fails both
}

}  // namespace dvs::core
