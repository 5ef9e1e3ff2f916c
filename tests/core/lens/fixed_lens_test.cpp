// The integer lens (fixed_lens.hpp) and the integer mesh through it, held to the double
// LensModel and RollingShutterWarp. Bounds are in pixels at the test lens's focal length.
#include "dvs/core/fixed/fixed_lens.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "dvs/core/fixed/fixed_convert.hpp"
#include "dvs/core/fixed/fixed_mesh.hpp"
#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/mesh/warp_mesh.hpp"
#include "test_lenses.hpp"

namespace dvs::core::fx {
namespace {

constexpr double kQ30 = 1073741824.0;
const Intrinsics kFrame = test::kActionFrame;

using test::action_fisheye;
using test::phone_standard;
LensModel barrel_standard() {  // strong barrel, the kind that folds: valid radius matters
  return LensModel::radial_tangential(kFrame, {-0.28, 0.07, 0.001, -0.0008, 0.0});
}

std::int64_t q30(double v) {
  return std::llround(v * kQ30);
}

TEST(FixedLens, CordicAtan2SinCosAndIsqrtAgreeWithDouble) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), log_scale(-8.0, 12.0);
  double worst_atan = 0.0, worst_sin = 0.0, worst_cos = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const double a = angle(rng), m = std::exp2(log_scale(rng)) * kQ30;
    const auto y = static_cast<std::int64_t>(m * std::sin(a));
    const auto x = static_cast<std::int64_t>(m * std::cos(a));
    if (x == 0 && y == 0) {
      continue;
    }
    const double got = static_cast<double>(fixed_atan2(y, x)) / kQ30;
    double err = std::abs(got - std::atan2(static_cast<double>(y), static_cast<double>(x)));
    err = std::min(err, 2 * M_PI - err);  // +-pi are the same direction
    worst_atan = std::max(worst_atan, err);
    std::int64_t s = 0, c = 0;
    fixed_sin_cos(q30(a), s, c);
    const double aq = static_cast<double>(q30(a)) / kQ30;
    worst_sin = std::max(worst_sin, std::abs(static_cast<double>(s) / kQ30 - std::sin(aq)));
    worst_cos = std::max(worst_cos, std::abs(static_cast<double>(c) / kQ30 - std::cos(aq)));
  }
  std::printf("[fixed lens] worst atan2 %.2e rad, sin %.2e, cos %.2e\n", worst_atan, worst_sin,
              worst_cos);
  // Q.30 resolution is 9.3e-10; 40 CORDIC steps leave ~1e-12 of their own.
  EXPECT_LT(worst_atan, 2e-9);
  EXPECT_LT(worst_sin, 3e-9);
  EXPECT_LT(worst_cos, 3e-9);
  EXPECT_EQ(fixed_atan2(0, 0), 0);
  EXPECT_NEAR(static_cast<double>(fixed_atan2(0, -5)) / kQ30, M_PI, 1e-9);
  EXPECT_NEAR(static_cast<double>(fixed_atan2(-1, 0)) / kQ30, -M_PI / 2, 1e-9);
  for (std::uint64_t n : {0ull, 1ull, 2ull, 3ull, 4ull, 99ull, 1ull << 40, (1ull << 62) + 12345}) {
    const std::uint64_t r = fixed_isqrt(0, n);
    EXPECT_LE(static_cast<long double>(r) * r, static_cast<long double>(n));
    EXPECT_GT(static_cast<long double>(r + 1) * (r + 1), static_cast<long double>(n));
  }
  // 2^100 + 1 needs the high word: sqrt = 2^50.
  EXPECT_EQ(fixed_isqrt(1ull << 36, 1), 1ull << 50);
}

// Rays over a lens's field and pixels over its frame: the integer distortion and its inverse
// against the double model.
struct Agreement {
  double project_px = 0.0, unproject_px = 0.0;
  int rays = 0, refused_both = 0, refused_mismatch = 0, unconverged = 0, max_iterations = 0;
};

Agreement agreement(const LensModel& lens) {
  const FixedLens f = to_fixed(lens);
  const Intrinsics& k = lens.intrinsics();
  const double focal = std::max(k.fx, k.fy);
  Agreement a;
  const double max_theta = std::min(lens.valid_radius() * 1.05, 1.62);
  for (int i = 0; i <= 40; ++i) {
    const double theta = lens.kind() == LensKind::kRadialTangential
                             ? std::atan(lens.valid_radius() * 1.05 * i / 40.0)
                             : max_theta * i / 40.0;
    for (int j = 0; j < 24; ++j) {
      const double phi = 2 * M_PI * j / 24 + 0.05;
      // Unnormalized, at the scale of the mesh's rays (Q.30 of a few focal lengths).
      const Eigen::Vector3d ray =
          3.7 * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                std::cos(theta));
      auto expected = lens.project(ray);
      // Beyond where the mesh places unimageable rays (4·max(W, H) from the centre) no answer is
      // used; the integer model refuses past 1024 focal lengths.
      if (expected &&
          (*expected - Eigen::Vector2d(k.cx, k.cy)).norm() > 4.0 * std::max(k.width, k.height)) {
        continue;
      }
      std::int64_t xd = 0, yd = 0;
      const bool ok = fixed_distort_ray(f, q30(ray.x()), q30(ray.y()), q30(ray.z()), xd, yd);
      ++a.rays;
      if (!expected || !ok) {
        // Exactly at the valid radius the two may round to different sides.
        const bool at_edge =
            std::abs((lens.kind() == LensKind::kFisheye ? theta : std::tan(theta)) -
                     lens.valid_radius()) < 1e-6;
        (expected.has_value() == ok || at_edge ? a.refused_both : a.refused_mismatch) += 1;
        continue;
      }
      const Eigen::Vector2d px(k.fx * xd / kQ30 + k.cx, k.fy * yd / kQ30 + k.cy);
      a.project_px = std::max(a.project_px, (px - *expected).norm());
    }
  }
  for (int y = 0; y <= k.height; y += k.height / 18) {
    for (int x = 0; x <= k.width; x += k.width / 32) {
      const Unprojection expected =
          lens.unproject({static_cast<double>(x), static_cast<double>(y)});
      const FixedUnprojection got =
          fixed_undistort(f, q30((x - k.cx) / k.fx), q30((y - k.cy) / k.fy));
      a.max_iterations = std::max(a.max_iterations, got.iterations);
      if (!expected.converged) {
        continue;
      }
      a.unconverged += got.converged ? 0 : 1;
      const Eigen::Vector3d ray =
          Eigen::Vector3d(got.x / kQ30, got.y / kQ30, got.z / kQ30).normalized();
      const double angle = std::acos(std::clamp(ray.dot(expected.ray), -1.0, 1.0));
      a.unproject_px = std::max(a.unproject_px, angle * focal);
    }
  }
  return a;
}

TEST(FixedLens, DistortionAndItsInverseMatchTheDoubleModels) {
  for (const LensModel& lens : {action_fisheye(), phone_standard(), barrel_standard(),
                                LensModel::fisheye(kFrame, {0, 0, 0, 0})}) {
    const Agreement a = agreement(lens);
    std::printf(
        "[fixed lens] %s: project %.2e px, unproject %.2e px (angle x f), %d rays, %d "
        "refused by both, %d Newton steps at most\n",
        to_string(lens.kind()), a.project_px, a.unproject_px, a.rays, a.refused_both,
        a.max_iterations);
    // Q.30 of the normalized point is 1e-9 focal lengths: 1e-6 px at f = 1000, more far off
    // axis where the coefficients' own Q.30 rounding is multiplied by r^7 (2.3e-5 px measured
    // for the strong barrel at 4 frame widths out); the acos of a near-1 dot product adds its
    // own ~1e-8 rad floor to the unproject figure.
    EXPECT_LT(a.project_px, 5e-5) << lens.describe();
    EXPECT_LT(a.unproject_px, 5e-5) << lens.describe();
    EXPECT_EQ(a.refused_mismatch, 0) << lens.describe();
    EXPECT_EQ(a.unconverged, 0) << lens.describe();
    EXPECT_LE(a.max_iterations, 12) << lens.describe();
  }
}

TEST(FixedLens, ABadlyFittingLensIsRefusedByItsConversion) {
  EXPECT_THROW(to_fixed(LensModel::fisheye(kFrame, {5e9, 0, 0, 0})), std::invalid_argument);
  const FixedLens pinhole = to_fixed(LensModel::pinhole(kFrame));
  EXPECT_EQ(pinhole.kind, FixedLensKind::kPinhole);
}

// Row poses of a camera turning over the readout, and OIS offsets, in Q2.30 / Q20.12 and as the
// double warp sees them after the same rounding.
struct Frame {
  std::vector<FixedRowPose> fixed;
  std::vector<RowPose> rows;
  QuatQ30 virt_fixed;
  Quat virt;
};

Frame turning_frame(int n, double rate_scale) {
  Frame f;
  const Quat start = Quat::from_axis_angle({0.2, 1, -0.3}, 0.05);
  const Eigen::Vector3d rate = rate_scale * Eigen::Vector3d(0.03, 0.05, 0.01);
  for (int s = 0; s < n; ++s) {
    const double u = static_cast<double>(s) / (n - 1);
    const Quat q = normalized(conjugate(Quat::from_axis_angle(rate, rate.norm() * u)) * start);
    FixedRowPose p = to_fixed(RowPose{q, 1.5 * u - 0.5, -0.75 * u});
    f.fixed.push_back(p);
    f.rows.push_back({to_double(p.q), pixels_from_q12(p.ox), pixels_from_q12(p.oy)});
  }
  f.virt_fixed = to_fixed(Quat::from_axis_angle({1, 0, 0.1}, -0.02));
  f.virt = to_double(f.virt_fixed);
  return f;
}

TEST(FixedLens, IntegerMeshThroughALensMatchesTheDoubleWarp) {
  WarpMeshParams params;
  params.rows = 9;
  params.cols = 12;
  params.zoom = 1.12;
  const FixedMeshParams fp = to_fixed(params);
  for (const LensModel& lens : {action_fisheye(), phone_standard(), barrel_standard()}) {
    for (const LensOutput output : {LensOutput::kPinhole, LensOutput::kSameLens}) {
      const Intrinsics& k = lens.intrinsics();
      const FixedIntrinsics fk = to_fixed(k);
      const FixedLensSetup setup = to_fixed(lens, output);
      // The double warp sees the intrinsics as the integer one does (Q20.12).
      const Frame frame = turning_frame(9, 1.0);
      RollingShutterWarp warp(lens, params, output);
      warp.set_frame(frame.rows, frame.virt);
      const std::size_t n = warp.vertex_count();
      std::vector<MeshPoint> inv(n), fwd(n);
      const int unconverged = warp.inverse_mesh(inv);
      warp.forward_mesh(fwd);
      std::vector<PointQ12> finv(n), ffwd(n);
      const FixedMeshReport ri =
          fixed_inverse_mesh(fk, fp, setup, frame.fixed, frame.virt_fixed, finv);
      const FixedMeshReport rf =
          fixed_forward_mesh(fk, fp, setup, frame.fixed, frame.virt_fixed, ffwd);
      ASSERT_EQ(ri.error, FixedMeshError::kOk);
      ASSERT_EQ(rf.error, FixedMeshError::kOk);
      double worst_inv = 0.0, worst_fwd = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const MeshPoint a = to_double(finv[i]), b = to_double(ffwd[i]);
        worst_inv = std::max(worst_inv, std::hypot(a.x - inv[i].x, a.y - inv[i].y));
        worst_fwd = std::max(worst_fwd, std::hypot(b.x - fwd[i].x, b.y - fwd[i].y));
      }
      std::printf(
          "[fixed lens] %s -> %s: inverse %.2e px (%d outside/unconverged, double %d), "
          "forward %.2e px (%d outside)\n",
          to_string(lens.kind()), to_string(output), worst_inv, ri.unconverged + ri.outside_lens,
          unconverged, worst_fwd, rf.outside_lens);
      // The plain integer mesh's bound against the double one (tests/core/mesh, 3-4e-4 px
      // measured there): the lens's Q.30 adds 1e-5 px at most (the test above).
      EXPECT_LT(worst_inv, 1e-3) << lens.describe() << " " << to_string(output);
      EXPECT_LT(worst_fwd, 1e-3) << lens.describe() << " " << to_string(output);
      EXPECT_EQ(ri.unconverged + ri.outside_lens, unconverged);
    }
  }
}

TEST(FixedLens, PinholeThroughTheLensPathEqualsThePlainMesh) {
  // output_same_lens with a pinhole takes the lens code path; it must give the plain answer.
  WarpMeshParams params;
  params.zoom = 1.1;
  const FixedMeshParams fp = to_fixed(params);
  const FixedIntrinsics fk = to_fixed(kFrame);
  const Frame frame = turning_frame(12, 2.0);
  std::vector<PointQ12> plain(144), via_lens(144);
  fixed_inverse_mesh(fk, fp, frame.fixed, frame.virt_fixed, plain);
  fixed_inverse_mesh(fk, fp, FixedLensSetup{FixedLens{}, true}, frame.fixed, frame.virt_fixed,
                     via_lens);
  for (std::size_t i = 0; i < plain.size(); ++i) {
    EXPECT_NEAR(plain[i].x, via_lens[i].x, 1) << i;
    EXPECT_NEAR(plain[i].y, via_lens[i].y, 1) << i;
  }
}

TEST(FixedLens, RaysTheLensCannotImageLandFarOutsideAndAreCounted) {
  // Looking 60 degrees away from a phone lens (valid to ~50 degrees at most): nothing images.
  const LensModel lens = barrel_standard();
  const FixedLensSetup setup = to_fixed(lens, LensOutput::kSameLens);
  const std::vector<FixedRowPose> rows{to_fixed(RowPose{Quat::identity(), 0, 0})};
  const QuatQ30 away = to_fixed(Quat::from_axis_angle({0, 1, 0}, 60.0 * M_PI / 180.0));
  WarpMeshParams params;
  std::vector<PointQ12> out(144);
  const FixedMeshReport r =
      fixed_forward_mesh(to_fixed(kFrame), to_fixed(params), setup, rows, away, out);
  EXPECT_GT(r.outside_lens, 0);
  int far = 0;
  for (const PointQ12& p : out) {
    const MeshPoint m = to_double(p);
    const double d = std::hypot(m.x - kFrame.cx, m.y - kFrame.cy);
    far += std::abs(d - 4.0 * kFrame.width) < 0.01 ? 1 : 0;  // placed exactly there
  }
  EXPECT_EQ(far, r.outside_lens);
}

}  // namespace
}  // namespace dvs::core::fx
