// Time sync on a committed cut of the real phone capture (tests/data/phone, MIT, see LICENSE):
// KLT tracks of frame files 110..130 with the matching gyro and all frame times. The expected
// values are those tools/dvs_sync found on all 102 frame pairs (tests/data/phone/SYNC.md).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sensors/phone_capture.hpp"
#include "dvs/core/sync/match_file.hpp"
#include "dvs/core/sync/time_sync.hpp"

namespace dvs::core {
namespace {

const std::string kDir = std::string(DVS_SOURCE_DIR) + "/tests/data/phone";

struct PhoneFixture {
  SensorLog log = read_phone_capture(kDir);
  std::vector<MatchRow> rows = read_match_file(kDir + "/matches_110_130.csv");
};

SyncOptions phone_options() {
  SyncOptions o;
  o.axis_search = AxisSearch::kProper24;
  o.estimate_readout = true;
  o.readout_ns = 33'312'000;
  o.offset_min_ns = -60'000'000;
  o.offset_max_ns = 60'000'000;
  o.coarse_step_ns = 2'000'000;
  o.coarse_points_per_pair = 15;
  return o;
}

TEST(PhoneSync, FindsTheAxisMapOffsetAndReadoutOfTheFullCapture) {
  const PhoneFixture f;
  ASSERT_EQ(f.rows.size(), 1128u);
  // Frame file N is framestamp.txt's 1-based row N (0-based row N - 1).
  const SyncResult r = estimate_time_sync(make_sync_problem(f.log, f.rows, -1), phone_options());
  // camera = (-wy, -wx, -wz): the phone's axes are Gyroflow's XYZ (a landscape hold), a proper
  // rotation now that rates are integrated physically.
  EXPECT_EQ(orientation_from_camera_map(r.axis_map), "XYZ");
  EXPECT_NEAR(r.axis_map.determinant(), 1.0, 1e-12);
  // The centre row's offset (offset + readout/2) is what the data pins down best: 11.78 ms on
  // all frames; offset and readout alone trade off against each other on a short cut.
  const double centre_ms = (r.offset_ns + r.readout_ns / 2) / 1e6;
  EXPECT_NEAR(centre_ms, 11.78, 1.0);
  EXPECT_NEAR(r.offset_ns / 1e6, -3.14, 5.0);
  EXPECT_NEAR(r.readout_ns / 1e6, 29.8, 8.0);
  EXPECT_LT(r.median_px, 1.7);
  EXPECT_GT(r.median_px_initial, 2.0 * r.median_px);
  EXPECT_GT(r.median_px_no_rotation, 2.0 * r.median_px);
}

TEST(PhoneSync, NoReflectionFitsBetterThanTheProperMap) {
  // Searching all 48 signed permutations: with physical rates the best map must be a rotation; a
  // reflection winning would mean a sign convention is wrong somewhere.
  const PhoneFixture f;
  SyncOptions o = phone_options();
  o.axis_search = AxisSearch::kAll48;
  const SyncResult r = estimate_time_sync(make_sync_problem(f.log, f.rows, -1), o);
  EXPECT_EQ(orientation_from_camera_map(r.axis_map), "XYZ");
  EXPECT_NEAR(r.axis_map.determinant(), 1.0, 1e-12);
}

TEST(PhoneSync, TheZeroBasedReadingNeedsOneFrameMoreOffset) {
  const PhoneFixture f;
  SyncOptions o = phone_options();
  o.axis_search = AxisSearch::kFixed;
  o.axis_map = camera_map_from_orientation("XYZ");
  o.estimate_readout = false;
  const SyncResult one_based = estimate_time_sync(make_sync_problem(f.log, f.rows, -1), o);
  const SyncResult zero_based = estimate_time_sync(make_sync_problem(f.log, f.rows, 0), o);
  // The frame period is 33.3125 ms here; both readings explain the motion equally well, and the
  // README's "same clock" picks the one needing the smaller offset.
  EXPECT_NEAR((one_based.offset_ns - zero_based.offset_ns) / 1e6, 33.31, 0.3);
  EXPECT_NEAR(one_based.median_px, zero_based.median_px, 0.05);
  EXPECT_LT(std::llabs(one_based.offset_ns), std::llabs(zero_based.offset_ns));
}

TEST(MatchFile, RoundTripAndErrors) {
  const std::vector<MatchRow> rows = {
      {1, 2, 10.5, 20.25, 11, 21}, {1, 2, 0, 0, 1, 1}, {2, 3, 5, 5, 6, 6}};
  const auto back = parse_match_text(format_match_text(rows), "m.csv");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].ya, 20.25);
  EXPECT_EQ(back[2].frame_a, 2);
  EXPECT_THROW(parse_match_text("1,2,3,4,5,6\n", "m.csv"), SensorFormatError);
  EXPECT_THROW(parse_match_text("dvs-matches,1\n1,2,3,4,5\n", "m.csv"), SensorFormatError);
  EXPECT_THROW(parse_match_text("dvs-matches,1\n1,2,3,4,5,6\n2,3,0,0,0,0\n1,2,0,0,0,0\n", "m.csv"),
               SensorFormatError);
  const SyncProblem p = make_sync_problem(
      SensorLog{{}, {}, {{0, 0, 0}, {10, 0, 0}, {20, 0, 0}}, Intrinsics{1, 1, 0, 0, 4, 4}, ""},
      rows, -1);
  ASSERT_EQ(p.pairs.size(), 2u);
  EXPECT_EQ(p.pairs[0].frame_a, 0u);
  EXPECT_EQ(p.pairs[0].points.size(), 2u);
}

}  // namespace
}  // namespace dvs::core
