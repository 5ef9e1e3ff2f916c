#pragma once

// Integer-only twin of lens_model.hpp's distortion, for the fixed-point mesh (fixed_mesh.hpp):
// the same three models and formulas, on normalized coordinates in Q.30 (value = raw / 2^30).
// <cstdint>-level only; compiled with -mgeneral-regs-only on aarch64.
//
//   pinhole     (x, y) = (X/Z, Y/Z)
//   fisheye     theta = atan2(|(X, Y)|, Z) by CORDIC (40 steps, angle kept in Q.60),
//               theta_d = theta (1 + k1 theta^2 + ... + k4 theta^8), (x, y) = theta_d (X, Y)/|(X,
//               Y)|
//   radial-     (a, b) = (X/Z, Y/Z), OpenCV's k1, k2, p1, p2, k3 polynomial
//   tangential
//
// Inverses: the fisheye solves theta_d(theta) = |(x, y)| by Newton on theta (clamped to the
// valid field), then takes sin and cos by CORDIC; the radial-tangential model runs a 2-D Newton
// with the analytic Jacobian (Cramer's rule in 128 bits) and step halving, as the double model.
// Products are taken in 128 bits; the visible rounding is that of Q.30 (about 1e-9 of a focal
// length), so against the double model the error is a few 1e-6 px at f = 2000 px
// (tests/core/lens/fixed_lens_test.cpp states the bounds it holds).

#include <array>
#include <cstdint>

namespace dvs::core::fx {

enum class FixedLensKind : std::uint8_t { kPinhole, kFisheye, kRadialTangential };

struct FixedLens {
  FixedLensKind kind = FixedLensKind::kPinhole;
  // Q.30. Fisheye: k1..k4, then 0. Radial-tangential: k1, k2, p1, p2, k3 (OpenCV's order).
  std::array<std::int64_t, 5> coeffs{};
  // Q.30: the field the model may answer (LensModel::valid_radius): theta for the fisheye,
  // |(X/Z, Y/Z)| for radial-tangential; ignored for the pinhole.
  std::int64_t valid_radius = 0;
  int max_inverse_iterations = 30;
  // Newton stops when the re-distorted point is within this many Q.30 units of the asked one
  // (4 ≈ 3.7e-9 normalized, 7e-6 px at f = 2000 px).
  std::int64_t inverse_tolerance = 4;
};

// A ray (any scale, Q.30 or not: only ratios matter) -> distorted normalized point, Q.30.
// False when the lens cannot image it: behind the camera for the pinhole and radial-tangential
// models (Z <= 0), outside the valid field, or a normalized coordinate beyond +-2^40 (1024 focal
// lengths). The components must stay within +-2^62.
bool fixed_distort_ray(const FixedLens& lens, std::int64_t x, std::int64_t y, std::int64_t z,
                       std::int64_t& xd, std::int64_t& yd);

struct FixedUnprojection {
  std::int64_t x = 0, y = 0, z = std::int64_t{1} << 30;  // ray, Q.30 (fisheye: unit length)
  int iterations = 0;
  bool converged = false;
};

// Distorted normalized point (Q.30, |x|, |y| <= 2^40) -> ray.
FixedUnprojection fixed_undistort(const FixedLens& lens, std::int64_t xd, std::int64_t yd);

// Building blocks, exposed for their tests. Angles in Q.30 radians, values in Q.30.
std::int64_t fixed_atan2(std::int64_t y, std::int64_t x);  // in (-pi, pi]; 0 for (0, 0)
void fixed_sin_cos(std::int64_t angle, std::int64_t& sin_q30, std::int64_t& cos_q30);  // [-pi, pi]
std::uint64_t fixed_isqrt(std::uint64_t hi, std::uint64_t lo);  // floor(sqrt(hi·2^64 + lo))

}  // namespace dvs::core::fx
