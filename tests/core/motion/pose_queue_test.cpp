#include <gtest/gtest.h>

#include <vector>

#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/motion/pose_queue.hpp"

namespace dvs::core {
namespace {

std::vector<GyroSample> wobble(int n, TimeNs dt) {
  std::vector<GyroSample> s;
  for (int i = 0; i < n; ++i) {
    const double t = i * 1e-3;
    s.push_back({i * dt, {std::sin(3 * t), 2 * std::cos(5 * t), 0.5 * std::sin(11 * t)}});
  }
  return s;
}

TEST(PoseQueue, GyroQueueMatchesOfflineTrackWhileDataIsKept) {
  const auto gyro = wobble(500, 1'000'000);
  const auto track = OrientationTrack::from_gyro(gyro);
  GyroPoseQueue queue(64);
  for (std::size_t i = 0; i < gyro.size(); ++i) {
    queue.append(gyro[i]);
    const TimeNs newest = gyro[i].t_ns;
    queue.evict_before(newest - 40'000'000);
    if (i > 50) {
      for (TimeNs probe : {newest - 40'000'000, newest - 12'345'678, newest}) {
        const PoseLookup q = queue.at(probe);
        EXPECT_EQ(q.status, LookupStatus::kInside);
        EXPECT_LT(angle_between(q.q, track.at(probe).q), 1e-13);
      }
    }
  }
  EXPECT_LE(queue.poses().size(), 42u);
  EXPECT_EQ(queue.poses().ring().dropped(), 0u);
}

TEST(PoseQueue, EvictionKeepsTheSampleAtOrBeforeTheCut) {
  PoseQueue q(8);
  for (int i = 0; i < 5; ++i) {
    q.push({i * 10, Quat::from_axis_angle(Eigen::Vector3d::UnitX(), 0.1 * i)});
  }
  q.evict_before(25);
  ASSERT_EQ(q.size(), 3u);
  EXPECT_EQ(q.front().t_ns, 20);
  EXPECT_EQ(q.at(25).status, LookupStatus::kInside);
  EXPECT_EQ(q.at(19).status, LookupStatus::kClampedBefore);
  q.evict_before(1000);
  EXPECT_EQ(q.size(), 1u) << "the newest pose always stays";
  EXPECT_EQ(q.at(1000).status, LookupStatus::kClampedAfter);
}

TEST(PoseQueue, OverflowPoliciesDropOldestOrThrow) {
  PoseQueue dropping(3, OverflowPolicy::kDropOldest);
  PoseQueue strict(3, OverflowPolicy::kThrow);
  for (int i = 0; i < 3; ++i) {
    dropping.push({i, Quat::identity()});
    strict.push({i, Quat::identity()});
  }
  dropping.push({3, Quat::identity()});
  EXPECT_EQ(dropping.size(), 3u);
  EXPECT_EQ(dropping.front().t_ns, 1);
  EXPECT_EQ(dropping.ring().dropped(), 1u);
  EXPECT_THROW(strict.push({3, Quat::identity()}), std::length_error);
  EXPECT_EQ(strict.back().t_ns, 2);
  EXPECT_THROW(strict.push({2, Quat::identity()}), std::invalid_argument);
  EXPECT_THROW(PoseQueue(1), std::invalid_argument);
}

TEST(PoseQueue, RejectedGyroSampleLeavesQueueUnchanged) {
  GyroPoseQueue q(4, OverflowPolicy::kThrow);
  q.append({0, {0, 0, 0}});
  q.append({10, {1, 0, 0}});
  const Quat before = q.poses().back().q;
  EXPECT_THROW(q.append({10, {1, 0, 0}}), std::invalid_argument);
  q.append({20, {0, 0, 0}});
  q.append({30, {0, 0, 0}});
  EXPECT_THROW(q.append({40, {5, 0, 0}}), std::length_error);
  EXPECT_EQ(q.latest_time(), 30);
  // The refused sample was not integrated: the orientation is still the one at t = 10.
  EXPECT_LT(angle_between(q.poses().back().q, before), 1e-15);
}

TEST(OisQueue, InterpolatesAndEvicts) {
  OisQueue q(4);
  q.push({0, 0.0, 0.0});
  q.push({10, 1.0, -1.0});
  q.push({20, 3.0, -1.0});
  EXPECT_DOUBLE_EQ(q.at(15).ox, 2.0);
  EXPECT_EQ(q.at(25).status, LookupStatus::kClampedAfter);
  q.evict_before(12);
  EXPECT_EQ(q.at(9).status, LookupStatus::kClampedBefore);
  EXPECT_DOUBLE_EQ(q.at(12).oy, -1.0);
}

}  // namespace
}  // namespace dvs::core
