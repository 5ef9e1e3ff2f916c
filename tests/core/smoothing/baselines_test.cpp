#include "dvs/core/smoothing/baselines.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace dvs::core::smoothing {
namespace {

constexpr TimeNs kMs = 1'000'000;

double seconds(TimeNs t) {
  return static_cast<double>(t) * 1e-9;
}

// Pan about y at `rate` rad/s plus a sinusoid of `amp` rad at `hz` about x.
OrientationFn pan_with_shake(double rate, double amp, double hz) {
  return [=](TimeNs t) {
    const double s = seconds(t);
    return rotation_exp({amp * std::sin(2 * M_PI * hz * s), rate * s, 0.0});
  };
}

double shake_angle(const Quat& v, const Quat& r) {
  return angle_between(v, r);
}

TEST(GaussianSmoothing, ConstantPathIsUnchanged) {
  const Quat fixed = rotation_exp({0.1, -0.2, 0.3});
  const auto real = [&](TimeNs) { return fixed; };
  const Quat v = gaussian_smoothed(real, 1000 * kMs, {});
  EXPECT_LT(angle_between(v, fixed), 1e-12);
}

TEST(GaussianSmoothing, KeepsAPanAndAttenuatesShakeAsItsTransferFunction) {
  const double amp = 0.02, hz = 2.0;
  GaussianOptions opt;
  opt.sigma_ns = 200 * kMs;
  const auto real = pan_with_shake(0.3, amp, hz);
  // At a peak of the sinusoid, the smoothed x angle is amp * exp(-(2 pi f sigma)^2 / 2).
  const TimeNs t = 2125 * kMs;  // sin(2 pi 2 * 2.125) = 1
  const Quat v = gaussian_smoothed(real, t, opt);
  const Eigen::Vector3d rv = rotation_log(v);
  const double expected = amp * std::exp(-0.5 * std::pow(2 * M_PI * hz * 0.2, 2));
  EXPECT_NEAR(rv.x(), expected, 2e-4);
  EXPECT_NEAR(rv.y(), 0.3 * seconds(t), 2e-4);
}

// With a look-ahead, the window is one-sided: the smoother must not see past it, must follow a
// constant-rate pan without the lag a one-sided mean would have, and must be the offline
// smoother exactly once the look-ahead covers the window.
TEST(GaussianSmoothing, LookAheadLimitsTheWindowAndFollowsAPanWithoutLag) {
  GaussianOptions opt;
  opt.sigma_ns = 300 * kMs;
  opt.max_future_ns = 200 * kMs;
  const TimeNs t = 2000 * kMs;
  const auto pan = pan_with_shake(0.4, 0.0, 1.0);
  const auto pan_then_jump = [&](TimeNs s) {
    return s > t + opt.max_future_ns ? rotation_exp({0.3, 0.0, 0.0}) * pan(s) : pan(s);
  };
  const Quat a = gaussian_smoothed(pan, t, opt);
  EXPECT_LT(angle_between(a, gaussian_smoothed(pan_then_jump, t, opt)), 1e-15);
  EXPECT_LT(angle_between(a, pan(t)), 1e-9);  // a one-sided mean would lag by ~0.08 rad
  opt.max_future_ns = 0;                      // purely causal
  EXPECT_LT(angle_between(gaussian_smoothed(pan, t, opt), pan(t)), 1e-9);
  // The jump after t + 200 ms is seen by the offline smoother (the test can tell them apart).
  GaussianOptions offline = opt;
  offline.max_future_ns = -1;
  EXPECT_GT(angle_between(gaussian_smoothed(pan_then_jump, t, offline), a), 1e-3);
  opt.max_future_ns = 900 * kMs;  // = 3 sigma: the whole window
  const auto shaky = pan_with_shake(0.3, 0.02, 2.0);
  EXPECT_LT(angle_between(gaussian_smoothed(shaky, t, opt), gaussian_smoothed(shaky, t, offline)),
            1e-15);
}

// At the end of the data (a log that ends with the video) the window keeps the samples the data
// has: a frame there is the online Gaussian at the look-ahead that is left, exactly; a pan is
// still followed without lag; and where the shrinking starts nothing jumps. Reading the held poses
// past the end (what the lookups give there) instead bends the fit toward a camera that stopped.
TEST(GaussianSmoothing, AtTheEndOfTheDataTheLookAheadShrinksToWhatIsLeft) {
  GaussianOptions opt;
  opt.sigma_ns = 300 * kMs;
  opt.max_future_ns = 1000 * kMs;  // the window reads 900 ms ahead, 3 sigma
  const TimeNs end = 3000 * kMs;
  DataSpan data;
  data.last = end;
  const auto shaky = pan_with_shake(0.3, 0.02, 2.0);
  const auto pan = pan_with_shake(0.4, 0.0, 1.0);
  // As the stabilizer's lookups answer: past the end, the last pose held.
  const auto held = [end](const OrientationFn& f) {
    return [=](TimeNs s) { return f(std::min(s, end)); };
  };
  const auto held_shaky = held(shaky);
  const auto held_pan = held(pan);
  double worst_lag_if_held = 0.0;
  for (TimeNs t = end - 1200 * kMs; t <= end; t += 7 * kMs) {
    const Quat v = gaussian_smoothed(held_shaky, t, opt, data);
    GaussianOptions left = opt;
    left.max_future_ns = std::min(opt.max_future_ns, (end - t) / opt.step_ns * opt.step_ns);
    EXPECT_LT(angle_between(v, gaussian_smoothed(shaky, t, left)), 1e-15) << t;
    EXPECT_LT(angle_between(gaussian_smoothed(held_pan, t, opt, data), pan(t)), 1e-9) << t;
    worst_lag_if_held =
        std::max(worst_lag_if_held, angle_between(gaussian_smoothed(held_pan, t, opt), pan(t)));
  }
  EXPECT_GT(worst_lag_if_held, 1e-3);  // the test tells the rule from reading held poses
  // No jump where the window starts to shrink (900 ms before the end): over 10 ms steps there,
  // the path's velocity changes by less than 1 % of the largest step in the 400 ms before.
  const auto at = [&](TimeNs s) { return gaussian_smoothed(held_shaky, s, opt, data); };
  const auto step_after = [&](TimeNs t) {
    return Eigen::Vector3d(rotation_log(at(t + 10 * kMs) * conjugate(at(t))));
  };
  const TimeNs shrink = end - 900 * kMs;
  double inside = 0.0;
  for (TimeNs t = shrink - 400 * kMs; t < shrink - 20 * kMs; t += 10 * kMs) {
    inside = std::max(inside, step_after(t).norm());
  }
  for (TimeNs t = shrink - 10 * kMs; t <= shrink + 10 * kMs; t += 5 * kMs) {
    EXPECT_LT((step_after(t) - step_after(t - 10 * kMs)).norm(), 0.01 * inside) << t;
  }
  // Unbounded data: the same bits as without a span.
  EXPECT_EQ(rotation_log(gaussian_smoothed(shaky, 2000 * kMs, opt, DataSpan{})),
            rotation_log(gaussian_smoothed(shaky, 2000 * kMs, opt)));
}

// The same at the start of the data (history shorter than the window), and for a time outside
// the data (a model's warm-up before the log): the frame's own, held, pose and what data there is.
TEST(GaussianSmoothing, AtTheStartOfTheDataTheHistoryShrinksToWhatThereIs) {
  GaussianOptions opt;
  opt.sigma_ns = 300 * kMs;
  opt.max_future_ns = 400 * kMs;
  const TimeNs start = 1000 * kMs;
  DataSpan data;
  data.first = start;
  const auto pan = pan_with_shake(0.4, 0.0, 1.0);
  const auto held_pan = [&](TimeNs s) { return pan(std::max(s, start)); };
  for (TimeNs t = start; t <= start + 1000 * kMs; t += 11 * kMs) {
    EXPECT_LT(angle_between(gaussian_smoothed(held_pan, t, opt, data), pan(t)), 1e-9) << t;
  }
  const auto shaky = pan_with_shake(0.3, 0.02, 2.0);
  EXPECT_EQ(rotation_log(gaussian_smoothed(shaky, start + 905 * kMs, opt, data)),
            rotation_log(gaussian_smoothed(shaky, start + 905 * kMs, opt)));
  // Before the data: continuous as the time enters it.
  const auto held_shaky = [&](TimeNs s) { return shaky(std::max(s, start)); };
  const double across = angle_between(gaussian_smoothed(held_shaky, start - 1 * kMs, opt, data),
                                      gaussian_smoothed(held_shaky, start, opt, data));
  EXPECT_LT(across, 1e-3);
  EXPECT_LT(
      angle_between(gaussian_smoothed(held_shaky, start - 2000 * kMs, opt, data), shaky(start)),
      1e-12);  // nothing of the data within reach: the held pose itself
}

TEST(ExponentialSmoothing, LookAheadEqualToTimeConstantTracksAPan) {
  ExponentialOptions opt;
  opt.time_constant_ns = 300 * kMs;
  opt.lookahead_ns = 300 * kMs;
  opt.step_ns = 1 * kMs;
  const auto real = pan_with_shake(0.5, 0.0, 1.0);
  CausalExponentialSmoother s(opt);
  Quat v;
  TimeNs t = 0;
  for (int k = 0; k < 150; ++k) {
    t = k * 33 * kMs;
    v = s.next(real, t);
  }
  // After settling, the lag of a first-order filter equals its time constant (to O(step)).
  EXPECT_LT(shake_angle(v, real(t)), 0.5 * 0.002);
}

TEST(ExponentialSmoothing, AttenuatesHighFrequencyShake) {
  ExponentialOptions opt;
  const double amp = 0.02, hz = 6.0;
  const auto real = pan_with_shake(0.0, amp, hz);
  CausalExponentialSmoother s(opt);
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    const Quat v = s.next(real, k * 33 * kMs);
    if (k > 60) {
      worst = std::max(worst, rotation_log(v).norm());
    }
  }
  // First-order gain at 6 Hz with tau = 0.4 s: 1 / sqrt(1 + (2 pi f tau)^2) ~ 0.066.
  EXPECT_LT(worst, 0.1 * amp);
  EXPECT_GT(worst, 0.03 * amp);
}

TEST(ExponentialSmoothing, IsCausalWithinItsLookAhead) {
  ExponentialOptions opt;
  const auto a = pan_with_shake(0.2, 0.01, 3.0);
  const TimeNs cut = 3000 * kMs;
  const auto b = [&](TimeNs t) { return t > cut ? rotation_exp({1.0, 1.0, 1.0}) : a(t); };
  CausalExponentialSmoother sa(opt), sb(opt);
  for (int k = 0; k < 120; ++k) {
    const TimeNs t = k * 20 * kMs;
    const Quat va = sa.next(a, t);
    const Quat vb = sb.next(b, t);
    if (t + opt.lookahead_ns <= cut) {
      EXPECT_LT(angle_between(va, vb), 1e-12) << "frame " << k;
    } else {
      EXPECT_GT(angle_between(va, vb), 1e-3) << "frame " << k;
    }
  }
}

TEST(ExponentialSmoothing, RejectsTimeGoingBackwards) {
  CausalExponentialSmoother s;
  const auto real = pan_with_shake(0.0, 0.0, 1.0);
  s.next(real, 100 * kMs);
  EXPECT_THROW(s.next(real, 100 * kMs), std::invalid_argument);
}

TEST(LimitDeviation, ClampsTheAngleAndKeepsTheDirection) {
  const Quat real = rotation_exp({0.0, 0.1, 0.0});
  const Quat virt = rotation_exp({0.2, 0.0, 0.0}) * real;
  const Quat limited = limit_deviation(virt, real, 0.05);
  EXPECT_NEAR(angle_between(limited, real), 0.05, 1e-9);
  EXPECT_LT(angle_between(limit_deviation(virt, real, 0.5), virt), 1e-12);
  const Eigen::Vector3d d = rotation_log(limited * conjugate(real));
  EXPECT_NEAR(d.normalized().x(), 1.0, 1e-9);
}

TEST(BaselinePaths, OneVirtualPosePerFrame) {
  const auto real = pan_with_shake(0.1, 0.01, 4.0);
  std::vector<TimeNs> times;
  for (int k = 0; k < 30; ++k) {
    times.push_back(k * 33 * kMs);
  }
  GaussianOptions g;
  g.max_deviation_rad = 0.004;
  const PosePath gp = offline_gaussian_path(real, times, g);
  const PosePath ep = causal_exponential_path(real, times);
  ASSERT_EQ(gp.size(), times.size());
  ASSERT_EQ(ep.size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_EQ(gp.t_ns[k], times[k]);
    EXPECT_LE(angle_between(gp.q[k], real(times[k])), 0.004 + 1e-9);
  }
}

}  // namespace
}  // namespace dvs::core::smoothing
