#include "dvs/core/sync/time_sync.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>
#include <stdexcept>

#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/sensors/axis_map.hpp"

namespace dvs::core {
namespace {

struct Truth {
  TimeNs offset_ns = 37'300'000;
  TimeNs readout_ns = 24'000'000;
  Eigen::Matrix3d axis_map = signed_permutation_from_letters("yXZ");  // a proper rotation
  double noise_px = 0.3;
};

// A shaky hand-held motion in device axes, 200 Hz for 3 s; 15 frame pairs of tracked points
// made with the true offset, readout and axis map.
SyncProblem make_problem(const Truth& truth, unsigned seed) {
  SyncProblem p;
  p.intrinsics = Intrinsics{573.85, 575.04, 406.0, 309.0, 800, 600};
  std::vector<GyroSample> image_gyro;
  for (int i = 0; i <= 600; ++i) {
    const double t = i * 0.005;
    const Eigen::Vector3d w(0.9 * std::sin(5.1 * t) + 0.3 * std::sin(17.0 * t + 1.0),
                            0.7 * std::sin(3.7 * t + 0.4) + 0.4 * std::cos(13.0 * t),
                            0.3 * std::sin(7.3 * t + 2.0));
    p.gyro.push_back({i * 5'000'000LL, w});
    image_gyro.push_back({i * 5'000'000LL, truth.axis_map * w});
  }
  const OrientationTrack track = OrientationTrack::from_gyro(image_gyro);
  for (int k = 0; k < 16; ++k) {
    p.frames.push_back({500'000'000LL + k * 33'366'667LL, 10'000'000, truth.readout_ns});
  }
  Eigen::Matrix3d K;
  K << p.intrinsics.fx, 0, p.intrinsics.cx, 0, p.intrinsics.fy, p.intrinsics.cy, 0, 0, 1;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, truth.noise_px);
  const auto row_time = [&](std::size_t f, double y) {
    return p.frames[f].t_start_ns + truth.offset_ns +
           static_cast<TimeNs>(std::llround(truth.readout_ns * y / p.intrinsics.height));
  };
  for (std::size_t f = 0; f + 1 < p.frames.size(); ++f) {
    FramePairMatches pair{f, f + 1, {}};
    for (int gy = 0; gy < 5; ++gy) {
      for (int gx = 0; gx < 6; ++gx) {
        const Eigen::Vector2d a(60.0 + 130.0 * gx, 50.0 + 120.0 * gy);
        // x_b depends on its own row time: a few fixed-point steps converge.
        Eigen::Vector2d b = a;
        for (int it = 0; it < 6; ++it) {
          const Eigen::Matrix3d R =
              to_rotation_matrix(track.relative(row_time(f, a.y()), row_time(f + 1, b.y())).q);
          const Eigen::Vector3d q = K * R * K.inverse() * Eigen::Vector3d(a.x(), a.y(), 1);
          b = q.head<2>() / q.z();
        }
        pair.points.push_back({a, b + Eigen::Vector2d(noise(rng), noise(rng)), {}, {}});
      }
    }
    p.pairs.push_back(pair);
  }
  return p;
}

// A coarser grid than the default keeps the tests quick under emulation; the cost is unimodal
// within +-4 ms of the truth for this motion.
SyncOptions fast_options() {
  SyncOptions o;
  o.offset_min_ns = -120'000'000;
  o.offset_max_ns = 120'000'000;
  o.coarse_step_ns = 4'000'000;
  o.coarse_points_per_pair = 12;
  return o;
}

TEST(TimeSync, RecoversOffsetWithKnownMapAndReadout) {
  const Truth truth;
  const SyncProblem p = make_problem(truth, 1);
  SyncOptions o = fast_options();
  o.axis_map = truth.axis_map;
  o.readout_ns = truth.readout_ns;
  const SyncResult r = estimate_time_sync(p, o);
  EXPECT_LT(std::llabs(r.offset_ns - truth.offset_ns), 1'000'000) << r.offset_ns;
  EXPECT_LT(r.median_px, 0.6);  // noise is 0.3 px per axis
  EXPECT_GT(r.median_px_initial, 2.0 * r.median_px);
  EXPECT_GT(r.median_px_no_rotation, 5.0);
}

TEST(TimeSync, RecoversOffsetReadoutAndAxisMapTogether) {
  const Truth truth;
  const SyncProblem p = make_problem(truth, 2);
  SyncOptions o = fast_options();
  o.axis_search = AxisSearch::kProper24;
  o.estimate_readout = true;
  o.readout_min_ns = 0;
  o.readout_max_ns = 40'000'000;
  const SyncResult r = estimate_time_sync(p, o);
  EXPECT_EQ(letters_from_signed_permutation(r.axis_map), "yXZ");
  EXPECT_LT(std::llabs(r.offset_ns - truth.offset_ns), 1'000'000) << r.offset_ns;
  EXPECT_LT(std::llabs(r.readout_ns - truth.readout_ns), 1'000'000) << r.readout_ns;
  ASSERT_EQ(r.axis_map_costs.size(), 24u);
  EXPECT_LT(r.median_px, 0.6);
}

TEST(TimeSync, TellsAReflectionFromItsNegation) {
  Truth truth;
  truth.axis_map = signed_permutation_from_letters("YXZ");  // the paper dataset's swap, det -1
  const SyncProblem p = make_problem(truth, 6);
  SyncOptions o = fast_options();
  o.axis_search = AxisSearch::kAll48;
  o.readout_ns = truth.readout_ns;
  const SyncResult r = estimate_time_sync(p, o);
  EXPECT_EQ(letters_from_signed_permutation(r.axis_map), "YXZ");
  EXPECT_LT(std::llabs(r.offset_ns - truth.offset_ns), 1'000'000) << r.offset_ns;
  // -M conjugates the same way; only the rate sign tells them apart, and it must.
  const double at_truth =
      median_of(sync_residuals(p, truth.offset_ns, truth.readout_ns, truth.axis_map));
  const double negated =
      median_of(sync_residuals(p, truth.offset_ns, truth.readout_ns, -truth.axis_map));
  EXPECT_GT(negated, 10.0 * at_truth);
}

TEST(TimeSync, NegativeOffsetAndNoRollingShutter) {
  Truth truth;
  truth.offset_ns = -81'234'000;
  truth.readout_ns = 0;
  const SyncProblem p = make_problem(truth, 3);
  SyncOptions o = fast_options();
  o.axis_map = truth.axis_map;
  o.readout_ns = 0;
  const SyncResult r = estimate_time_sync(p, o);
  EXPECT_LT(std::llabs(r.offset_ns - truth.offset_ns), 1'000'000) << r.offset_ns;
}

TEST(TimeSync, ResidualsAreSmallOnlyAtTheTruth) {
  const Truth truth;
  const SyncProblem p = make_problem(truth, 4);
  const double at_truth =
      median_of(sync_residuals(p, truth.offset_ns, truth.readout_ns, truth.axis_map));
  const double off_by_10ms =
      median_of(sync_residuals(p, truth.offset_ns + 10'000'000, truth.readout_ns, truth.axis_map));
  EXPECT_LT(at_truth, 0.6);
  EXPECT_GT(off_by_10ms, 3.0 * at_truth);
}

TEST(TimeSync, NoiseFreeDataIsSolvedToTheSearchTolerance) {
  Truth truth;
  truth.noise_px = 0.0;
  const SyncProblem p = make_problem(truth, 1);
  SyncOptions o = fast_options();
  o.axis_map = truth.axis_map;
  o.readout_ns = truth.readout_ns;
  const SyncResult r = estimate_time_sync(p, o);
  EXPECT_LT(std::llabs(r.offset_ns - truth.offset_ns), 2 * o.offset_tolerance_ns) << r.offset_ns;
  EXPECT_LT(r.median_px, 0.01);
}

TEST(TimeSync, RefusesEmptyOrInconsistentProblems) {
  SyncProblem p = make_problem(Truth{}, 5);
  SyncProblem no_points = p;
  no_points.pairs.clear();
  EXPECT_THROW(estimate_time_sync(no_points), std::invalid_argument);
  SyncProblem bad_index = p;
  bad_index.pairs[0].frame_b = 99;
  EXPECT_THROW(estimate_time_sync(bad_index), std::invalid_argument);
  SyncOptions bad = fast_options();
  bad.trim_fraction = 0.0;
  EXPECT_THROW(estimate_time_sync(p, bad), std::invalid_argument);
}

TEST(GoldenSection, FindsTheMinimumOfAParabola) {
  int calls = 0;
  const double x = golden_section_minimize(
      [&](double v) {
        ++calls;
        return (v - 1.234) * (v - 1.234);
      },
      -10.0, 10.0, 1e-6);
  EXPECT_NEAR(x, 1.234, 1e-6);
  EXPECT_LT(calls, 60);
  EXPECT_DOUBLE_EQ(median_of({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(median_of({4, 1, 2, 3}), 2.5);
}

}  // namespace
}  // namespace dvs::core
