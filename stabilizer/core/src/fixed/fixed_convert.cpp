#include "dvs/core/fixed/fixed_convert.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dvs::core::fx {
namespace {

std::int32_t to_format(double v, int frac_bits, bool* saturated, const char* what) {
  if (std::isnan(v)) {
    throw std::invalid_argument(std::string(what) + ": NaN has no fixed-point value");
  }
  const double scaled = std::nearbyint(std::ldexp(v, frac_bits));
  if (scaled > 2147483647.0 || scaled < -2147483648.0) {
    if (saturated != nullptr) {
      *saturated = true;
    }
    return scaled > 0 ? INT32_MAX : INT32_MIN;
  }
  return static_cast<std::int32_t>(scaled);
}

}  // namespace

std::int32_t to_q30(double v, bool* saturated) {
  return to_format(v, kQuatFracBits, saturated, "to_q30");
}
std::int32_t rate_to_q25(double v, bool* saturated) {
  return to_format(v, kRateFracBits, saturated, "rate_to_q25");
}
std::int32_t pixels_to_q12(double v, bool* saturated) {
  return to_format(v, kPixelFracBits, saturated, "pixels_to_q12");
}

double from_q30(std::int32_t v) {
  return std::ldexp(static_cast<double>(v), -kQuatFracBits);
}
double rate_from_q25(std::int32_t v) {
  return std::ldexp(static_cast<double>(v), -kRateFracBits);
}
double pixels_from_q12(std::int32_t v) {
  return std::ldexp(static_cast<double>(v), -kPixelFracBits);
}

QuatQ30 to_fixed(const Quat& q) {
  const double n = norm(q);
  if (!std::isfinite(n) || n == 0.0) {
    throw std::invalid_argument("to_fixed(Quat): not a finite, non-zero quaternion");
  }
  return {to_q30(q.x / n), to_q30(q.y / n), to_q30(q.z / n), to_q30(q.w / n)};
}

Quat to_double(const QuatQ30& q) {
  return {from_q30(q.x), from_q30(q.y), from_q30(q.z), from_q30(q.w)};
}

GyroSampleQ to_fixed(const GyroSample& s, bool* saturated) {
  return {s.t_ns, rate_to_q25(s.omega.x(), saturated), rate_to_q25(s.omega.y(), saturated),
          rate_to_q25(s.omega.z(), saturated)};
}

OisSampleQ to_fixed(const OisSample& s, bool* saturated) {
  return {s.t_ns, pixels_to_q12(s.ox, saturated), pixels_to_q12(s.oy, saturated)};
}

FixedIntrinsics to_fixed(const Intrinsics& k, bool* saturated) {
  return {pixels_to_q12(k.fx, saturated),
          pixels_to_q12(k.fy, saturated),
          pixels_to_q12(k.cx, saturated),
          pixels_to_q12(k.cy, saturated),
          k.width,
          k.height};
}

FixedRowPose to_fixed(const RowPose& p, bool* saturated) {
  return {to_fixed(p.q), pixels_to_q12(p.ox, saturated), pixels_to_q12(p.oy, saturated)};
}

FixedMeshParams to_fixed(const WarpMeshParams& p) {
  FixedMeshParams f;
  f.rows = p.rows;
  f.cols = p.cols;
  bool saturated = false;
  f.zoom_q28 = to_format(p.zoom, 28, &saturated, "to_fixed(WarpMeshParams).zoom");
  f.max_inverse_iterations = p.max_inverse_iterations;
  const std::int32_t tol = pixels_to_q12(p.inverse_tolerance_px, &saturated);
  f.inverse_tolerance_q12 = tol < 1 ? 1 : tol;
  return f;
}

FixedLens to_fixed(const LensModel& lens) {
  const auto q30 = [](double v, const char* what) {
    const double scaled = std::nearbyint(std::ldexp(v, kQuatFracBits));
    if (!(std::abs(scaled) < std::ldexp(1.0, 62))) {
      throw std::invalid_argument(std::string("to_fixed(LensModel): ") + what + " " +
                                  std::to_string(v) + " does not fit Q.30 in 64 bits");
    }
    return static_cast<std::int64_t>(scaled);
  };
  FixedLens f;
  switch (lens.kind()) {
    case LensKind::kPinhole:
      f.kind = FixedLensKind::kPinhole;
      return f;
    case LensKind::kFisheye:
      f.kind = FixedLensKind::kFisheye;
      break;
    case LensKind::kRadialTangential:
      f.kind = FixedLensKind::kRadialTangential;
      break;
  }
  for (std::size_t i = 0; i < f.coeffs.size(); ++i) {
    f.coeffs[i] = q30(lens.coeffs()[i], "distortion coefficient");
  }
  f.valid_radius = q30(lens.valid_radius(), "valid radius");
  return f;
}

FixedLensSetup to_fixed(const LensModel& lens, LensOutput output) {
  return {to_fixed(lens), output == LensOutput::kSameLens};
}

PointQ12 to_fixed(const MeshPoint& p, bool* saturated) {
  return {pixels_to_q12(p.x, saturated), pixels_to_q12(p.y, saturated)};
}

MeshPoint to_double(const PointQ12& p) {
  return {pixels_from_q12(p.x), pixels_from_q12(p.y)};
}

}  // namespace dvs::core::fx
