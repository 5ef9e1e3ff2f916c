#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace dvs::engine::testing {

// Central finite differences of `loss` with respect to `param` (a float buffer the loss reads),
// checked against `analytic` at every index (or every `stride`-th one). Loss values are doubles
// accumulated from float outputs, so eps must stay well above float noise; tol is relative to
// max(1, |fd|) plus `abs_tol`.
inline void expect_gradient(const std::string& what, float* param, std::size_t n,
                            const std::vector<float>& analytic, const std::function<double()>& loss,
                            float eps, double tol, std::size_t stride = 1) {
  ASSERT_EQ(analytic.size(), n) << what;
  for (std::size_t i = 0; i < n; i += stride) {
    const float saved = param[i];
    param[i] = saved + eps;
    const double plus = loss();
    param[i] = saved - eps;
    const double minus = loss();
    param[i] = saved;
    const double fd = (plus - minus) / (2.0 * double(eps));
    ASSERT_NEAR(analytic[i], fd, tol * std::max(1.0, std::abs(fd)))
        << what << " index " << i << " of " << n;
  }
}

// Finite differences judged on the tensor's own scale: at every `stride`-th index the analytic
// value must match the central difference, or, where a kink (ReLU, a max-pool winner) lies
// within eps of the point, one of the one-sided differences (the gradient there is one side's
// slope; at smooth points all three agree). The largest such error must stay within
// rel_tol * max_i |central_i|, and the tensor must have a gradient at all (scale > min_scale),
// so a zero, sign-flipped or mis-scaled gradient fails (its error is 1, 2 or |1 - factor| times
// the scale) whatever the tensor's magnitude. Returns the relative error reached.
inline double expect_gradient_scaled(const std::string& what, float* param, std::size_t n,
                                     const std::vector<float>& analytic,
                                     const std::function<double()>& loss, float eps, double rel_tol,
                                     std::size_t stride = 1, double min_scale = 1e-6) {
  EXPECT_EQ(analytic.size(), n) << what;
  if (analytic.size() != n) {
    return 1.0;
  }
  const double base = loss();
  double scale = 0.0, worst = 0.0;
  std::size_t worst_i = 0;
  double worst_fd = 0.0;
  for (std::size_t i = 0; i < n; i += stride) {
    const float saved = param[i];
    param[i] = saved + eps;
    const double up = double(param[i]) - double(saved);
    const double plus = loss();
    param[i] = saved - eps;
    const double down = double(saved) - double(param[i]);
    const double minus = loss();
    param[i] = saved;
    const double central = (plus - minus) / (up + down);
    const double forward = (plus - base) / up;
    const double backward = (base - minus) / down;
    scale = std::max(scale, std::abs(central));
    const double a = analytic[i];
    const double err =
        std::min(std::abs(a - central), std::min(std::abs(a - forward), std::abs(a - backward)));
    if (err > worst) {
      worst = err;
      worst_i = i;
      worst_fd = central;
    }
  }
  loss();  // leave whatever the loss computes in its unperturbed state
  EXPECT_GT(scale, min_scale) << what << ": no gradient to check";
  const double rel = worst / std::max(scale, 1e-30);
  EXPECT_LE(rel, rel_tol) << what << ": |analytic - fd| = " << worst << " at index " << worst_i
                          << " (analytic " << analytic[worst_i] << ", central difference "
                          << worst_fd << "), gradient scale " << scale;
  return rel;
}

// sum_i r_i y_i in double: a scalar whose gradient with respect to y is r.
inline double weighted_sum(const std::vector<float>& y, const std::vector<float>& r) {
  double s = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    s += double(y[i]) * r[i];
  }
  return s;
}

}  // namespace dvs::engine::testing
