// flow_luma: the box-filter kernel against its plain reference (bit for bit, every depth and
// range), the level map against the formats' black and white, and the result against what the
// BGR path it replaced (4:2:0 -> BGR, area resize, BGR -> gray) gives for the same frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/video/flow_features.hpp"
#include "dvs/video/flow_luma.hpp"
#include "dvs/video/video_io.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

cv::Mat random_plane(cv::Size size, int bits, unsigned seed) {
  cv::Mat p(size, bits > 8 ? CV_16UC1 : CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(p, cv::RNG::UNIFORM, 0, 1 << bits);
  return p;
}

TEST(FlowLuma, KernelMatchesTheReferenceBitForBit) {
  struct Case {
    cv::Size in, out;
  };
  const Case cases[] = {{{1920, 1080}, {480, 270}},
                        {{320, 180}, {160, 90}},
                        {{96, 60}, {32, 20}},
                        {{120, 90}, {40, 45}},
                        {{64, 36}, {64, 36}},
                        // Uneven blocks: the 60x34 model's DIS size from 1080p and from the
                        // 640x360 training renders, and ratios with no common factor.
                        {{1920, 1080}, {480, 272}},
                        {{640, 360}, {480, 272}},
                        {{202, 98}, {61, 37}},
                        {{33, 17}, {1, 1}},
                        {{7, 5}, {6, 5}}};
  unsigned seed = 1;
  for (const Case& c : cases) {
    for (const int bits : {8, 10}) {
      for (const bool full : {false, true}) {
        const cv::Mat y = random_plane(c.in, bits, seed++);
        cv::Mat fast, ref;
        flow_luma(y, {bits, full}, c.out, fast);
        flow_luma_reference(y, {bits, full}, c.out, ref);
        ASSERT_EQ(fast.size(), c.out);
        ASSERT_EQ(fast.type(), CV_8UC1);
        EXPECT_EQ(cv::norm(fast, ref, cv::NORM_INF), 0.0)
            << c.in << " -> " << c.out << ", " << bits << " bits, full range " << full;
      }
    }
  }
}

TEST(FlowLuma, BlackAndWhiteOfEachFormatMapToZeroAnd255) {
  struct Case {
    LumaFormat f;
    int black, white;
  };
  const Case cases[] = {
      {{8, false}, 16, 235}, {{8, true}, 0, 255}, {{10, false}, 64, 940}, {{10, true}, 0, 1023}};
  for (const Case& c : cases) {
    const int type = c.f.bits > 8 ? CV_16UC1 : CV_8UC1;
    cv::Mat gray;
    flow_luma(cv::Mat(64, 64, type, cv::Scalar(c.black)), c.f, {16, 16}, gray);
    EXPECT_EQ(cv::norm(gray, cv::NORM_INF), 0.0) << c.f.bits << " " << c.f.full_range;
    flow_luma(cv::Mat(64, 64, type, cv::Scalar(c.white)), c.f, {16, 16}, gray);
    EXPECT_EQ(cv::countNonZero(gray == 255), 256) << c.f.bits << " " << c.f.full_range;
    // Below black (limited range's footroom) clamps instead of wrapping.
    if (!c.f.full_range) {
      flow_luma(cv::Mat(64, 64, type, cv::Scalar(c.black / 2)), c.f, {16, 16}, gray);
      EXPECT_EQ(cv::norm(gray, cv::NORM_INF), 0.0);
    }
  }
}

// The luma path reads what the BGR path read: the BT.601 grey weights of a BT.601 4:2:0 -> BGR
// conversion add the colour back up to the luma.
TEST(FlowLuma, AgreesWithTheBgrToGrayPathItReplaced) {
  const cv::Mat bgr = testing::textured_image({1920, 1080}, 5);
  cv::Mat i420;
  cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);  // limited range, BT.601
  cv::Mat back, small, old_gray;
  cv::cvtColor(i420, back, cv::COLOR_YUV2BGR_I420);
  cv::resize(back, small, {480, 270}, 0, 0, cv::INTER_AREA);
  cv::cvtColor(small, old_gray, cv::COLOR_BGR2GRAY);
  cv::Mat gray;
  flow_luma(i420.rowRange(0, 1080), {8, false}, {480, 270}, gray);
  cv::Mat d;
  cv::absdiff(gray, old_gray, d);
  EXPECT_LT(cv::mean(d)[0], 1.0);
  EXPECT_LE(cv::norm(d, cv::NORM_INF), 6.0);
}

// On the bundled phone sample (800x600, DIS at 480x272: uneven blocks), at the bundled model's
// flow input size: the network input from the luma plane against the one from the BGR frame that
// dvs_run fed the model before. DIS answers to such a change in its input the way it answers to
// its next preset (both move the sample's small flow by about 30 % RMS); a wrong plane, scale or
// level map moves it far more.
TEST(FlowLuma, NetworkInputOnThePhoneSampleStaysCloseToTheBgrPath) {
  const std::string clip = std::string(DVS_TEST_DATA_DIR) + "/phone-sample/sample.mp4";
  VideoReader reader(clip, {PixelLayout::kI420, true});
  const cv::Size size(reader.info().width, reader.info().height);
  BgrConverter to_bgr(reader.info());
  const FlowFeatureOptions fo{60, 34, 480, FlowPreset::kUltrafast};
  FlowFeatures luma(fo, size, {});
  FlowFeatures bgr(fo, size, {});
  // The scale of a change the model already shrugs off: DIS's next preset on the same frames.
  FlowFeatures bgr_fast({60, 34, 480, FlowPreset::kFast}, size, {});
  std::vector<float> a(luma.input_size()), b(bgr.input_size()), c(bgr.input_size());
  double preset2 = 0.0;
  cv::Mat frame, frame_bgr;
  double diff2 = 0.0, flow2 = 0.0, worst = 0.0;
  core::FrameTiming timing{0, 0, 0};
  for (int k = 0; reader.read(frame); ++k) {
    to_bgr.convert(frame, frame_bgr);
    timing.t_start_ns = k * 33'333'333LL;
    const bool have = luma.push_i420(frame, luma_format_of(reader), timing, a);
    EXPECT_EQ(bgr.push(frame_bgr, timing, b), have);
    bgr_fast.push(frame_bgr, timing, c);
    if (!have)
      continue;
    for (std::size_t i = 0; i < a.size(); ++i) {
      diff2 += (a[i] - b[i]) * (a[i] - b[i]);
      flow2 += b[i] * b[i];
      preset2 += (c[i] - b[i]) * (c[i] - b[i]);
      worst = std::max(worst, static_cast<double>(std::abs(a[i] - b[i])));
    }
  }
  const double rel = std::sqrt(diff2 / flow2);
  const double rel_preset = std::sqrt(preset2 / flow2);
  std::printf(
      "phone sample network flow input, luma vs BGR: RMS difference %.3f of the RMS flow "
      "(%.4f px), largest %.3f px; DIS fast vs ultrafast on BGR: %.3f\n",
      rel, std::sqrt(flow2 / (a.size() * (reader.next_index() - 1))), worst, rel_preset);
  EXPECT_LT(rel, 1.5 * rel_preset);
}

// Three samples to two outputs weigh them 2:1 and 1:2, so rows (a, b, c) with a over every value
// and b at both ends of the range reach every weighted sum this geometry can make: each level's
// threshold is met exactly and missed by one step, where the kernel's fast level map must still
// equal the reference's division and rounding. Across and down the plane, at 8, 10 and 16 bits.
// (Sums between those steps occur with other geometries; the random cases above reach them.)
TEST(FlowLuma, UnevenBlocksMeetEveryLevelThresholdExactly) {
  for (const int bits : {8, 10, 16}) {
    const int top = (1 << bits) - 1;
    const int bs[] = {0, 1, top - 1, top};
    cv::Mat across(4 * (top + 1), 3, bits > 8 ? CV_16UC1 : CV_8UC1);
    for (int a = 0; a <= top; ++a) {
      for (int k = 0; k < 4; ++k) {
        const int r = 4 * a + k;
        const int v[3] = {a, bs[k], top - a};
        for (int c = 0; c < 3; ++c) {
          if (bits > 8) {
            across.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(v[c]);
          } else {
            across.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(v[c]);
          }
        }
      }
    }
    const cv::Mat down = across.t();
    for (const bool full : {false, true}) {
      cv::Mat fast, ref;
      flow_luma(across, {bits, full}, {2, across.rows}, fast);
      flow_luma_reference(across, {bits, full}, {2, across.rows}, ref);
      EXPECT_EQ(cv::norm(fast, ref, cv::NORM_INF), 0.0) << bits << " bits across, full " << full;
      flow_luma(down, {bits, full}, {down.cols, 2}, fast);
      flow_luma_reference(down, {bits, full}, {down.cols, 2}, ref);
      EXPECT_EQ(cv::norm(fast, ref, cv::NORM_INF), 0.0) << bits << " bits down, full " << full;
    }
  }
}

// Uneven blocks are the exact area mean: within one level of OpenCV's area filter (which rounds
// to the plane's depth before the level map, and weighs in float), and a flat plane stays flat.
TEST(FlowLuma, UnevenBlocksAgreeWithOpenCvsAreaFilter) {
  const cv::Mat y = random_plane({1280, 720}, 8, 9);
  cv::Mat gray, area;
  flow_luma(y, {8, true}, {480, 272}, gray);
  cv::resize(y, area, {480, 272}, 0, 0, cv::INTER_AREA);
  EXPECT_LE(cv::norm(gray, area, cv::NORM_INF), 1.0);  // full range 8-bit: the identity map
  EXPECT_LT(cv::norm(gray, area, cv::NORM_L1) / static_cast<double>(gray.total()), 0.1);
  flow_luma(cv::Mat(1080, 1920, CV_8UC1, cv::Scalar(77)), {8, true}, {480, 272}, gray);
  EXPECT_EQ(cv::norm(gray - 77, cv::NORM_INF), 0.0);
}

// A size larger than the plane has no area mean: cv::resize enlarges it, the reference refuses.
TEST(FlowLuma, LargerSizesGoThroughOpenCv) {
  const cv::Mat y = random_plane({40, 30}, 8, 4);
  cv::Mat gray, linear;
  flow_luma(y, {8, true}, {50, 20}, gray);
  cv::resize(y, linear, {50, 20}, 0, 0, cv::INTER_AREA);
  EXPECT_EQ(cv::norm(gray, linear, cv::NORM_INF), 0.0);
  EXPECT_THROW(flow_luma_reference(y, {8, true}, {50, 20}, gray), std::invalid_argument);
}

TEST(FlowLuma, BadInputIsRefused) {
  cv::Mat gray;
  EXPECT_THROW(flow_luma(cv::Mat(), {8, false}, {4, 4}, gray), std::invalid_argument);
  EXPECT_THROW(flow_luma(cv::Mat(8, 8, CV_16UC1), {8, false}, {4, 4}, gray), std::invalid_argument);
  EXPECT_THROW(flow_luma(cv::Mat(8, 8, CV_8UC1), {10, false}, {4, 4}, gray), std::invalid_argument);
  EXPECT_THROW(flow_luma(cv::Mat(8, 8, CV_8UC1), {8, false}, {0, 4}, gray), std::invalid_argument);
  EXPECT_THROW(flow_luma(cv::Mat(8, 8, CV_8UC3), {8, false}, {4, 4}, gray), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::video
