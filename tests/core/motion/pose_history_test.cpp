#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/motion/pose_history.hpp"
#include "dvs/core/motion/pose_queue.hpp"

namespace dvs::core {
namespace {

constexpr TimeNs kMs = 1'000'000;

// Orientation with a known closed form: rotation about a fixed axis by angle 0.5·t (t in s).
const Eigen::Vector3d kAxis = Eigen::Vector3d(1, 2, 3).normalized();
Quat closed_form(TimeNs t) {
  return Quat::from_axis_angle(kAxis, 0.5 * static_cast<double>(t) * 1e-9);
}

OrientationTrack make_track(TimeNs begin, TimeNs end) {
  std::vector<TimedQuat> s;
  for (TimeNs t = begin; t <= end; t += kMs) {
    s.push_back({t, closed_form(t)});
  }
  return OrientationTrack(std::move(s));
}

Quat read(const float* f) {
  return {f[0], f[1], f[2], f[3]};
}

TEST(PoseHistory, RealFeaturesAreRelativeToTheAnchorInAscendingTime) {
  const auto track = make_track(0, 3'000 * kMs);
  const HistoryParams params;
  std::vector<float> out(params.real_floats());
  ASSERT_EQ(out.size(), 84u);
  const TimeNs T = 1'500 * kMs;
  const HistoryStatus status = real_history_features(track, T, params, out);
  EXPECT_TRUE(status.complete());
  for (int j = -10; j <= 10; ++j) {
    const Quat got = read(&out[static_cast<std::size_t>(4 * (j + 10))]);
    // Relative to A = q(T − Δ): rotation by 0.5·(j + 1)·Δ about the axis.
    const Quat expected = Quat::from_axis_angle(kAxis, 0.5 * (j + 1) * 0.040);
    EXPECT_LT(angle_between(got, expected), 1e-6) << "j = " << j;
    EXPECT_GE(got.w, 0.0f);
  }
  // j = −1 is the anchor itself: exactly identity.
  EXPECT_NEAR(out[4 * 9 + 3], 1.0f, 1e-7);
}

TEST(PoseHistory, ClampsAndReportsWhenTheFutureIsMissing) {
  const auto track = make_track(0, 1'600 * kMs);
  const HistoryParams params;
  std::vector<float> out(params.real_floats());
  const HistoryStatus status = real_history_features(track, 1'500 * kMs, params, out);
  EXPECT_EQ(status.clamped, 8);  // T + 3Δ = 1.62 s … T + 10Δ lie beyond the 1.6 s of data
  const Quat last = read(&out[80]);
  const Quat expected = closed_form(1'600 * kMs) * conjugate(closed_form(1'460 * kMs));
  EXPECT_LT(angle_between(last, expected), 1e-6);
}

TEST(PoseHistory, VirtualFeaturesUseTheQueueOrFallBackToReal) {
  const auto real = make_track(0, 3'000 * kMs);
  const HistoryParams params;
  const TimeNs T = 2'000 * kMs;
  std::array<float, 8> out{};
  PoseQueue virtual_queue(16);
  // Empty queue: both virtual poses are the real ones.
  HistoryStatus status = virtual_history_features(virtual_queue, real, T, params, out);
  EXPECT_EQ(status.virtual_from_real, 2);
  EXPECT_LT(angle_between(read(&out[0]), Quat::from_axis_angle(kAxis, -0.5 * 0.040)), 1e-6);
  EXPECT_NEAR(out[7], 1.0f, 1e-7);

  // Virtual poses: a constant orientation V from 1.93 s on (sparse frame times).
  const Quat v = Quat::from_axis_angle(Eigen::Vector3d::UnitY(), 0.2);
  for (TimeNs t : {1'930 * kMs, 1'963 * kMs, 1'996 * kMs}) {
    virtual_queue.push({t, v});
  }
  status = virtual_history_features(virtual_queue, real, T, params, out);
  // T − 2Δ = 1.92 s precedes the queue → real; T − Δ = 1.96 s is inside → V.
  EXPECT_EQ(status.virtual_from_real, 1);
  EXPECT_TRUE(status.complete());
  const Quat anchor_inv = conjugate(closed_form(T - 40 * kMs));
  EXPECT_LT(angle_between(read(&out[0]), closed_form(1'920 * kMs) * anchor_inv), 1e-6);
  EXPECT_LT(angle_between(read(&out[4]), v * anchor_inv), 1e-6);
}

TEST(PoseHistory, VirtualPosesInterpolateAtTheirOwnTimes) {
  const auto real = make_track(0, 3'000 * kMs);
  PoseQueue virtual_queue(16);
  const Quat a = Quat::from_axis_angle(Eigen::Vector3d::UnitX(), 0.1);
  const Quat b = Quat::from_axis_angle(Eigen::Vector3d::UnitX(), 0.4);
  virtual_queue.push({1'000 * kMs, a});
  virtual_queue.push({1'100 * kMs, b});
  const PoseLookup mid = virtual_pose_at(virtual_queue, real, 1'025 * kMs);
  EXPECT_LT(angle_between(mid.q, Quat::from_axis_angle(Eigen::Vector3d::UnitX(), 0.175)), 1e-12);
}

TEST(PoseHistory, ParametersShapeTheOutput) {
  const auto track = make_track(0, 3'000 * kMs);
  HistoryParams params;
  params.step_ns = 20 * kMs;
  params.past_real = 3;
  params.future_real = 1;
  std::vector<float> out(params.real_floats());
  ASSERT_EQ(out.size(), 20u);
  real_history_features(track, 1'000 * kMs, params, out);
  EXPECT_LT(angle_between(read(&out[0]), Quat::from_axis_angle(kAxis, 0.5 * -2 * 0.020)), 1e-6);
  std::vector<float> wrong(19);
  EXPECT_THROW(real_history_features(track, 0, params, wrong), std::invalid_argument);
  params.step_ns = 0;
  EXPECT_THROW(real_history_features(track, 0, params, out), std::invalid_argument);
}

TEST(OutputStep, ComposesAndSoftThresholds) {
  const Quat prev = Quat::from_axis_angle(Eigen::Vector3d::UnitZ(), 0.3);
  const Quat delta = Quat::from_axis_angle(Eigen::Vector3d::UnitX(), 0.01);
  EXPECT_LT(angle_between(apply_network_output(delta, prev), delta * prev), 1e-15);
  // Unnormalized output is normalized; a near-zero output means identity.
  const Quat scaled{delta.x * 3, delta.y * 3, delta.z * 3, delta.w * 3};
  EXPECT_LT(angle_between(apply_network_output(scaled, prev), delta * prev), 1e-15);
  EXPECT_LT(angle_between(apply_network_output({0, 0, 0, 1e-9}, prev), prev), 1e-15);
  // Soft threshold: |xyz| = sin(0.005) shrinks by 0.0006; below the threshold → identity.
  OutputOptions opts;
  opts.soft_threshold = kReferenceSoftThreshold;
  const Quat v = apply_network_output(delta, prev, opts);
  const double expected_angle = 2 * std::asin(std::sin(0.005) - 0.0006);
  EXPECT_NEAR(angle_between(v, prev), expected_angle, 1e-6);
  const Quat tiny = Quat::from_axis_angle(Eigen::Vector3d::UnitY(), 0.001);
  EXPECT_LT(angle_between(apply_network_output(tiny, prev, opts), prev), 1e-15);
}

}  // namespace
}  // namespace dvs::core
