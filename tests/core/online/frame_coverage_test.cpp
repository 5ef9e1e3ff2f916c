// Which frames a gyro log covers (dvs_run's coverage check): a frame needs the gyro over its own
// readout only, and the messages name exactly the frames left out.
#include "dvs/core/online/frame_coverage.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace dvs::core::online {
namespace {

constexpr TimeNs kMs = 1'000'000;

// 90 frames at 30 fps from 0, readout 20 ms.
std::vector<FrameTiming> clip_frames() {
  std::vector<FrameTiming> f;
  for (int k = 0; k < 90; ++k) {
    f.push_back({k * 33'333'333LL, 10 * kMs, 20 * kMs});
  }
  return f;
}

std::vector<GyroSample> gyro_between(TimeNs from, TimeNs to) {
  std::vector<GyroSample> g;
  for (TimeNs t = from; t <= to; t += 5 * kMs) {
    g.push_back({t, {0.0, 0.0, 0.0}});
  }
  return g;
}

TEST(FrameCoverage, ALogThatEndsWithTheVideoCoversEveryFrameAndItsLookAheadShrinks) {
  const auto frames = clip_frames();
  // First sample at the first row, last at the last frame's last row (2966.7 + 20 ms).
  const auto c = frame_coverage(frames, gyro_between(0, 2990 * kMs), 1000 * kMs);
  EXPECT_TRUE(c.complete());
  EXPECT_EQ(c.describe(), "");
  // Frames 60..89 have their centre + 1 s past 2990 ms (frame 60's centre is 2010 ms).
  EXPECT_EQ(c.shrunk_lookahead, 30u);
  EXPECT_EQ(c.describe_lookahead(),
            "the gyro ends 986.7 ms before the last frame's centre + 1000.0 ms of look-ahead: the "
            "look-ahead shrinks to the log over the last 30 frames");
  const auto spare = frame_coverage(frames, gyro_between(-1000 * kMs, 4000 * kMs), 1000 * kMs);
  EXPECT_EQ(spare.shrunk_lookahead, 0u);
  EXPECT_EQ(spare.describe_lookahead(), "");
}

TEST(FrameCoverage, OnlyFramesOutsideTheLogAreLeftOutAndNamedExactly) {
  const auto frames = clip_frames();
  // A frame's slot is its readout and half the 33.3 ms interval on either side: frame 89's
  // begins at 2950 ms. Ending before it leaves frame 89 out.
  EXPECT_TRUE(frame_coverage(frames, gyro_between(0, 2950 * kMs), 400 * kMs).complete());
  const auto end = frame_coverage(frames, gyro_between(0, 2945 * kMs), 400 * kMs);
  EXPECT_EQ(end.first, 0u);
  EXPECT_EQ(end.end, 89u);
  EXPECT_EQ(end.describe(),
            "the gyro (0.0 ms .. 2945.0 ms) does not reach frame 89 of the 90 (it ends 41.7 ms "
            "before the last frame's last row); it covers frames 0..88");
  const auto both = frame_coverage(frames, gyro_between(100 * kMs, 1500 * kMs), 400 * kMs);
  EXPECT_EQ(both.first, 2u);  // frame 2's slot ends at 86.7 + 16.7 ms, frame 1's at 70 ms
  EXPECT_EQ(both.end, 46u);   // frame 45 starts at 1500 ms, frame 46's slot at 1516.7 ms
  EXPECT_EQ(both.describe(),
            "the gyro (100.0 ms .. 1500.0 ms) does not reach frames 0..1 and frames 46..89 of the "
            "90 (it starts 100.0 ms after the first frame's first row, ends 1486.7 ms before the "
            "last frame's last row); it covers frames 2..45");
  const auto none = frame_coverage(frames, gyro_between(5000 * kMs, 6000 * kMs), 400 * kMs);
  EXPECT_TRUE(none.none());
  EXPECT_EQ(none.describe(), "the gyro (5000.0 ms .. 6000.0 ms) reaches none of the 90 frames");
  EXPECT_EQ(none.shrunk_lookahead, 0u);
}

// A GoPro's first GPMF payload starts 11 ms after its first (global-shutter) frame: that frame
// is kept, its pose the log's first; 20 ms after (beyond half the 33.4 ms interval), it is not.
TEST(FrameCoverage, ALogStartingWithinHalfAFrameAfterTheFirstFrameKeepsIt) {
  std::vector<FrameTiming> frames;
  for (int k = 0; k < 30; ++k) {
    frames.push_back({k * 33'366'667LL, 0, 0});
  }
  EXPECT_TRUE(frame_coverage(frames, gyro_between(11 * kMs, 1200 * kMs), 1000 * kMs).complete());
  EXPECT_EQ(frame_coverage(frames, gyro_between(20 * kMs, 1200 * kMs), 1000 * kMs).first, 1u);
}

TEST(FrameCoverage, ABottomToTopReadoutCountsBeforeTheStart) {
  // Read from 80 to 100 ms bottom to top, the first frame's slot begins 16.5 ms before 80 ms;
  // top to bottom (100 to 120 ms), 16.5 ms before 100 ms.
  const std::vector<FrameTiming> up{{100 * kMs, 0, -20 * kMs}, {133 * kMs, 0, -20 * kMs}};
  const std::vector<FrameTiming> down{{100 * kMs, 0, 20 * kMs}, {133 * kMs, 0, 20 * kMs}};
  const auto c = frame_coverage(up, gyro_between(0, 75 * kMs), 0);
  EXPECT_EQ(c.first, 0u);
  EXPECT_EQ(c.end, 1u);
  EXPECT_TRUE(frame_coverage(down, gyro_between(0, 75 * kMs), 0).none());
  EXPECT_TRUE(frame_coverage(up, gyro_between(0, 60 * kMs), 0).none());
}

}  // namespace
}  // namespace dvs::core::online
