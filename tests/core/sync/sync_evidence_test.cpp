#include "dvs/core/sync/sync_evidence.hpp"

#include <gtest/gtest.h>

#include <string>

namespace dvs::core {
namespace {

// An informative result under the default +-200 ms search: the figures of the real phone sample.
SyncResult phone_like() {
  SyncResult r;
  r.offset_ns = 259'000;
  r.median_px_no_rotation = 3.209;
  r.median_px = 1.552;
  r.axis_map_costs = {3.021, 1.987, 3.267, 3.464};
  return r;
}

bool says(const SyncEvidence& e, const std::string& what) {
  return e.reason.find(what) != std::string::npos;
}

TEST(SyncEvidence, AnInformativeFitPasses) {
  const SyncEvidence e = judge_sync(phone_like(), SyncOptions{});
  EXPECT_TRUE(e.informative) << e.reason;
  EXPECT_TRUE(e.reason.empty());
}

TEST(SyncEvidence, MotionAtTheEdgeOfItsLimit) {
  SyncResult r = phone_like();
  r.median_px_no_rotation = 0.25;
  r.median_px = 0.1;
  EXPECT_TRUE(judge_sync(r, {}).informative);
  r.median_px_no_rotation = 0.2499;
  const SyncEvidence e = judge_sync(r, {});
  EXPECT_FALSE(e.informative);
  EXPECT_TRUE(says(e, "barely moves")) << e.reason;
}

TEST(SyncEvidence, ImprovementOverNoRotation) {
  SyncResult r = phone_like();
  r.median_px_no_rotation = 2.0;
  r.median_px = 1.4;  // 70%: the limit
  EXPECT_TRUE(judge_sync(r, {}).informative);
  r.median_px = 1.401;
  SyncEvidence e = judge_sync(r, {});
  EXPECT_FALSE(e.informative);
  EXPECT_TRUE(says(e, "does not explain the image motion")) << e.reason;
  r.median_px = 2.364;  // the noise-only gyro
  r.median_px_no_rotation = 2.368;
  EXPECT_FALSE(judge_sync(r, {}).informative);
}

TEST(SyncEvidence, GapBetweenTheBestAxisMaps) {
  SyncResult r = phone_like();
  r.axis_map_costs = {1.0, 1.1, 2.0};  // 10%: the limit
  EXPECT_TRUE(judge_sync(r, {}).informative);
  r.axis_map_costs = {1.0, 1.0999, 2.0};
  SyncEvidence e = judge_sync(r, {});
  EXPECT_FALSE(e.informative);
  EXPECT_TRUE(says(e, "axis maps tie")) << e.reason;
  r.axis_map_costs = {0.0, 0.0, 0.0, 0.0, 0.0};  // the static scene's five maps at 0.000
  EXPECT_FALSE(judge_sync(r, {}).informative);
  r.axis_map_costs = {0.5};  // one map given (--axes): no gap to judge
  EXPECT_TRUE(judge_sync(r, {}).informative);
  r.axis_map_costs.clear();
  EXPECT_TRUE(judge_sync(r, {}).informative);
}

TEST(SyncEvidence, OffsetsAtOrBeyondTheEdgeOfTheSearch) {
  SyncResult r = phone_like();
  // +-200 ms searched: 5% of 400 ms = 20 ms kept clear of either end.
  for (const TimeNs inside : {-180'000'000LL, 180'000'000LL, 0LL}) {
    r.offset_ns = inside;
    EXPECT_TRUE(judge_sync(r, {}).informative) << inside;
  }
  for (const TimeNs edge : {-180'000'001LL, 180'000'001LL, -210'000'000LL, 214'500'000LL}) {
    r.offset_ns = edge;
    const SyncEvidence e = judge_sync(r, {});
    EXPECT_FALSE(e.informative) << edge;
    EXPECT_TRUE(says(e, "edge of the search") && says(e, "+-200 ms")) << e.reason;
  }
  r.offset_ns = 0;
  r.offset_at_search_edge = true;  // the coarse grid's first or last point
  EXPECT_FALSE(judge_sync(r, {}).informative);
}

TEST(SyncEvidence, EveryFailingTestIsNamed) {
  SyncResult r = phone_like();
  r.median_px = r.median_px_no_rotation;
  r.axis_map_costs = {1.0, 1.0};
  r.offset_ns = 199'000'000;
  const SyncEvidence e = judge_sync(r, {});
  EXPECT_TRUE(says(e, "does not explain") && says(e, "tie") && says(e, "edge")) << e.reason;
}

// A problem with no motion at all: every offset and map costs the same, the grid keeps its first
// point, and estimate_time_sync says that the offset is the search's edge.
TEST(SyncEvidence, AFlatCostIsFlaggedAtTheSearchEdge) {
  SyncProblem p;
  p.intrinsics = Intrinsics{250, 250, 160, 90, 320, 180};
  for (int i = 0; i <= 800; ++i) {
    p.gyro.push_back({-1'000'000'000LL + i * 5'000'000LL, Eigen::Vector3d::Zero()});
  }
  for (int k = 0; k < 6; ++k) {
    p.frames.push_back({k * 33'333'333LL, 0, 20'000'000});
  }
  for (int k = 0; k + 1 < 6; ++k) {
    FramePairMatches pair;
    pair.frame_a = static_cast<std::size_t>(k);
    pair.frame_b = static_cast<std::size_t>(k + 1);
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector2d x(20.0 + 13.0 * i, 10.0 + 7.5 * i);
      pair.points.push_back({x, x, {}, {}});
    }
    p.pairs.push_back(pair);
  }
  SyncOptions o;
  o.axis_search = AxisSearch::kProper24;
  const SyncResult r = estimate_time_sync(p, o);
  EXPECT_TRUE(r.offset_at_search_edge);
  const SyncEvidence e = judge_sync(r, o);
  EXPECT_FALSE(e.informative);
  EXPECT_TRUE(says(e, "barely moves") && says(e, "tie")) << e.reason;
}

}  // namespace
}  // namespace dvs::core
