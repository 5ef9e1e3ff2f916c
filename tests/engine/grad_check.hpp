#pragma once

#include <gtest/gtest.h>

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

// sum_i r_i y_i in double: a scalar whose gradient with respect to y is r.
inline double weighted_sum(const std::vector<float>& y, const std::vector<float>& r) {
  double s = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    s += double(y[i]) * r[i];
  }
  return s;
}

}  // namespace dvs::engine::testing
