#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "dvs/core/fixed/fixed_convert.hpp"
#include "dvs/core/fixed/fixed_quat.hpp"
#include "dvs/core/geometry/quat_interpolation.hpp"

namespace dvs::core::fx {
namespace {

constexpr double kLsb = 1.0 / (1 << 30);

Quat random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return normalized({n(rng), n(rng), n(rng), n(rng)});
}

double max_component_error(const QuatQ30& f, const Quat& d) {
  const Quat g = to_double(f);
  return std::max(
      {std::abs(g.x - d.x), std::abs(g.y - d.y), std::abs(g.z - d.z), std::abs(g.w - d.w)});
}

TEST(FixedQuat, ProductMatchesDoubleWithinOneLsb) {
  std::mt19937 rng(11);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const QuatQ30 a = to_fixed(random_rotation(rng));
    const QuatQ30 b = to_fixed(random_rotation(rng));
    bool saturated = false;
    const QuatQ30 p = mul(a, b, &saturated);
    EXPECT_FALSE(saturated);
    worst = std::max(worst, max_component_error(p, to_double(a) * to_double(b)));
  }
  // One rounding of the exact sum: at most half an LSB.
  EXPECT_LE(worst, 0.5 * kLsb + 1e-15);
}

TEST(FixedQuat, ProductOfOversizedInputsSaturatesAndSaysSo) {
  const QuatQ30 big{INT32_MAX, INT32_MAX, INT32_MAX, INT32_MAX};  // (2, 2, 2, 2)
  bool saturated = false;
  const QuatQ30 p = mul(big, big, &saturated);
  EXPECT_TRUE(saturated);
  EXPECT_EQ(p.w, INT32_MIN);  // w = 4 − 12 = −8 → clamped to −2
  EXPECT_EQ(p.x, INT32_MAX);  // x = 8 → clamped to 2
  bool neg = false;
  const QuatQ30 c = conjugate({INT32_MIN, 0, 0, 0}, &neg);
  EXPECT_TRUE(neg);
  EXPECT_EQ(c.x, INT32_MAX);
  EXPECT_EQ(norm_squared_q60({INT32_MIN, INT32_MIN, INT32_MIN, INT32_MIN}), UINT64_MAX);
}

TEST(FixedQuat, NewtonInverseSquareRootIsExactToTheLastBits) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 3000; ++i) {
    // Log-uniform n over [2^−30, 16).
    const double e = std::uniform_real_distribution<double>(-30.0, 3.99)(rng);
    const auto n = static_cast<std::uint64_t>(std::ldexp(std::exp2(e), 60));
    const InvSqrt r = inv_sqrt_q60(n);
    const double got = std::ldexp(static_cast<double>(r.mantissa_q60), -60 - r.shift);
    const double expected = 1.0 / std::sqrt(std::ldexp(static_cast<double>(n), -60));
    EXPECT_NEAR(got / expected, 1.0, 1e-15) << "n = " << n;
    EXPECT_LE(r.iterations, 7);
  }
  // Near unit length (the integration case) one step is enough.
  EXPECT_LE(inv_sqrt_q60((std::uint64_t{1} << 60) + (std::uint64_t{1} << 31)).iterations, 2);
}

TEST(FixedQuat, NormalizeGivesUnitNormAndRefusesDegenerateInput) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> scale(0.001, 1.9);
  double worst_norm = 0;
  for (int i = 0; i < 2000; ++i) {
    const Quat d = random_rotation(rng);
    const double s = scale(rng) / 2;  // components stay inside ±2
    QuatQ30 q{to_q30(d.x * s), to_q30(d.y * s), to_q30(d.z * s), to_q30(d.w * s)};
    ASSERT_EQ(normalize(q), NormalizeStatus::kOk);
    worst_norm = std::max(worst_norm, std::abs(norm(to_double(q)) - 1.0));
    // The input was rounded at scale s: 0.5 LSB / s relative, plus the output rounding.
    EXPECT_LT(max_component_error(q, d), kLsb / s + kLsb);
  }
  EXPECT_LT(worst_norm, 2.5 * kLsb);
  QuatQ30 tiny{1 << 10, 0, 0, 0};  // |q| = 2^−20
  const QuatQ30 before = tiny;
  EXPECT_EQ(normalize(tiny), NormalizeStatus::kDegenerate);
  EXPECT_EQ(tiny.x, before.x);
  QuatQ30 zero{0, 0, 0, 0};
  EXPECT_EQ(normalize(zero), NormalizeStatus::kDegenerate);
}

TEST(FixedQuat, NlerpMatchesDoubleNlerpOnTheShortestArc) {
  std::mt19937 rng(9);
  double worst = 0;
  for (int i = 0; i < 1000; ++i) {
    const Quat a = random_rotation(rng);
    Quat b = Quat::from_axis_angle(Eigen::Vector3d(1, 2, -1), 0.3) * a;
    if (i % 2 == 1) {
      b = {-b.x, -b.y, -b.z, -b.w};
    }
    const double u = (i % 17) / 16.0;
    const QuatQ30 f = nlerp(to_fixed(a), to_fixed(b), to_q30(u));
    worst = std::max(worst, angle_between(to_double(f), nlerp(a, b, u)));
  }
  EXPECT_LT(worst, 8 * kLsb);
  // Out-of-range u is clamped to the ends.
  const QuatQ30 a = to_fixed(Quat::from_axis_angle(Eigen::Vector3d::UnitX(), 0.2));
  const QuatQ30 b = to_fixed(Quat::from_axis_angle(Eigen::Vector3d::UnitX(), 0.4));
  EXPECT_LT(angle_between(to_double(nlerp(a, b, -5)), to_double(a)), 4 * kLsb);
  EXPECT_LT(angle_between(to_double(nlerp(a, b, INT32_MAX)), to_double(b)), 4 * kLsb);
}

TEST(FixedQuat, RotationMatrixMatchesDouble) {
  std::mt19937 rng(4);
  for (int i = 0; i < 500; ++i) {
    const QuatQ30 q = to_fixed(random_rotation(rng));
    const Eigen::Matrix3d r = to_rotation_matrix(to_double(q));
    const Mat3Q30 f = to_rotation_matrix(q);
    for (int k = 0; k < 9; ++k) {
      EXPECT_NEAR(from_q30(f.m[k]), r(k / 3, k % 3), 4 * kLsb);
    }
  }
}

TEST(FixedConvert, RoundsSaturatesAndRefusesNaN) {
  EXPECT_EQ(to_q30(1.0), kOne);
  EXPECT_EQ(to_q30(-0.5), -(kOne / 2));
  bool saturated = false;
  EXPECT_EQ(to_q30(2.0, &saturated), INT32_MAX);
  EXPECT_TRUE(saturated);
  saturated = false;
  EXPECT_EQ(rate_to_q25(-100.0, &saturated), INT32_MIN);
  EXPECT_TRUE(saturated);
  saturated = false;
  EXPECT_EQ(rate_to_q25(63.9, &saturated),
            static_cast<std::int32_t>(std::lround(63.9 * (1 << 25))));
  EXPECT_FALSE(saturated);
  EXPECT_EQ(pixels_to_q12(1.5), 6144);
  EXPECT_THROW(to_q30(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(to_fixed(Quat{0, 0, 0, 0}), std::invalid_argument);
  EXPECT_EQ(to_q30(std::numeric_limits<double>::infinity(), &saturated), INT32_MAX);
}

}  // namespace
}  // namespace dvs::core::fx
