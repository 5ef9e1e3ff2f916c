#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <string>
#include <utility>
#include <vector>

#include "dvs/video/optical_flow.hpp"
#include "dvs/video/video_io.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

cv::Mat shifted(const cv::Mat& img, double dx, double dy) {
  const cv::Matx23d m(1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(img, out, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  return out;
}

cv::Scalar interior_mean(const cv::Mat& flow) {
  const cv::Rect r(flow.cols / 6, flow.rows / 6, flow.cols * 2 / 3, flow.rows * 2 / 3);
  return cv::mean(flow(r));
}

TEST(FlowEstimator, MeasuresATranslationForwardAndBackward) {
  const cv::Mat a = testing::textured_image({480, 270}, 11);
  const cv::Mat b = shifted(a, 3.0, -2.0);
  FlowEstimator est({480, 270}, FlowPreset::kFast);
  const FlowPair f = est.compute(a, b);
  ASSERT_EQ(f.forward.type(), CV_32FC2);
  ASSERT_EQ(f.forward.size(), cv::Size(480, 270));
  const cv::Scalar fw = interior_mean(f.forward);
  const cv::Scalar bw = interior_mean(f.backward);
  EXPECT_NEAR(fw[0], 3.0, 0.3);
  EXPECT_NEAR(fw[1], -2.0, 0.3);
  EXPECT_NEAR(bw[0], -3.0, 0.3);
  EXPECT_NEAR(bw[1], 2.0, 0.3);
  // The streaming form gives the same flow.
  FlowPair g;
  EXPECT_FALSE(est.push(a, g));
  EXPECT_TRUE(est.push(b, g));
  EXPECT_NEAR(interior_mean(g.forward)[0], fw[0], 1e-3);
}

TEST(FlowEstimator, ResizesLargerFramesToTheFlowSize) {
  const cv::Mat a = testing::textured_image({960, 540}, 12);
  const cv::Mat b = shifted(a, 8.0, 0.0);  // 4 px at half resolution
  FlowEstimator est({480, 270}, FlowPreset::kUltrafast);
  const FlowPair f = est.compute(a, b);
  EXPECT_EQ(f.forward.size(), cv::Size(480, 270));
  EXPECT_NEAR(interior_mean(f.forward)[0], 4.0, 0.4);
}

// The estimator runs DIS from its finest level's image (see FlowEstimator): its flows must be
// OpenCV's own full-size DIS flows bit for bit, streamed over real frames (the bundled phone
// sample), for every preset and for sizes the finest level divides and does not; and at a size
// where DIS would change its levels (64x36) it must fall back to the plain call.
TEST(FlowEstimator, FlowsAreOpenCvsFullSizeDisBitForBit) {
  const std::string clip = std::string(DVS_TEST_DATA_DIR) + "/phone-sample/sample.mp4";
  VideoReader reader(clip);
  std::vector<cv::Mat> gray;
  cv::Mat frame;
  for (int k = 0; k < 6 && reader.read(frame); ++k) {
    gray.emplace_back();
    cv::cvtColor(frame, gray.back(), cv::COLOR_BGR2GRAY);
  }
  ASSERT_EQ(gray.size(), 6u);
  const std::pair<FlowPreset, int> presets[] = {
      {FlowPreset::kUltrafast, cv::DISOpticalFlow::PRESET_ULTRAFAST},
      {FlowPreset::kFast, cv::DISOpticalFlow::PRESET_FAST},
      {FlowPreset::kMedium, cv::DISOpticalFlow::PRESET_MEDIUM}};
  for (const auto& [preset, cv_preset] : presets) {
    for (const cv::Size size : {cv::Size(480, 272), cv::Size(480, 270), cv::Size(64, 36)}) {
      FlowEstimator est(size, preset);
      cv::Ptr<cv::DISOpticalFlow> plain = cv::DISOpticalFlow::create(cv_preset);
      cv::Mat prev;
      for (std::size_t k = 0; k < gray.size(); ++k) {
        cv::Mat small;
        cv::resize(gray[k], small, size, 0, 0, cv::INTER_AREA);
        FlowPair got;
        const bool have = est.push(small, got);
        ASSERT_EQ(have, k > 0);
        if (have) {
          cv::Mat fw, bw;
          plain->calc(prev, small, fw);
          plain->calc(small, prev, bw);
          ASSERT_EQ(got.forward.size(), size);
          EXPECT_EQ(cv::norm(got.forward, fw, cv::NORM_INF), 0.0)
              << "preset " << static_cast<int>(preset) << ", " << size << ", pair " << k;
          EXPECT_EQ(cv::norm(got.backward, bw, cv::NORM_INF), 0.0)
              << "preset " << static_cast<int>(preset) << ", " << size << ", pair " << k;
        }
        prev = small;
      }
    }
  }
}

TEST(RemoveOisMotion, SubtractsTheLensShiftAtEachPixelsOwnRowTime) {
  // Flow fields of constant value; the OIS offset is linear in time, so the correction at row y
  // with vertical flow v is exactly -(O(t1(y + v)) - O(t0(y))) scaled to flow pixels.
  const cv::Size frame(1920, 1080);
  const cv::Size flow_size(480, 270);
  core::FrameTiming f0{1'000'000'000, 0, 30'000'000};
  core::FrameTiming f1{1'033'000'000, 0, 30'000'000};
  const double ax = 200.0, ay = -100.0;  // px per second
  const OisSampler ois = [&](core::TimeNs t) {
    const double s = (static_cast<double>(t) - 1e9) * 1e-9;
    return Eigen::Vector2d(ax * s, ay * s);
  };
  const float v = 5.0f;
  cv::Mat flow(flow_size, CV_32FC2, cv::Scalar(1.0f, v));
  remove_ois_motion(flow, f0, f1, frame, ois);
  const double scale = 0.25;
  for (const int y : {0, 50, 133, 260}) {
    const double y1 = std::min(y + static_cast<double>(v), flow_size.height - 1.0);
    const double t0 = 1.0 + 0.030 * (y * 4.0) / 1080.0;
    const double t1 = 1.033 + 0.030 * (y1 * 4.0) / 1080.0;
    const double dx = ax * (t1 - t0) * scale;
    const double dy = ay * (t1 - t0) * scale;
    const cv::Vec2f got = flow.at<cv::Vec2f>(y, 17);
    EXPECT_NEAR(got[0], 1.0 - dx, 2e-3) << "row " << y;
    EXPECT_NEAR(got[1], v - dy, 2e-3) << "row " << y;
  }
}

TEST(RemoveOisMotion, CancelsALensShiftMeasuredByTheFlow) {
  // The second frame is the first moved by a lens shift of (+8, -4) full-frame pixels.
  const cv::Mat a = testing::textured_image({480, 270}, 21);
  const cv::Mat b = shifted(a, 2.0, -1.0);
  FlowEstimator est({480, 270}, FlowPreset::kFast);
  FlowPair f = est.compute(a, b);
  core::FrameTiming f0{0, 0, 20'000'000};
  core::FrameTiming f1{33'000'000, 0, 20'000'000};
  const OisSampler ois = [](core::TimeNs t) {
    return t < 30'000'000 ? Eigen::Vector2d(0, 0) : Eigen::Vector2d(8.0, -4.0);
  };
  remove_ois_motion(f.forward, f0, f1, {1920, 1080}, ois);
  remove_ois_motion(f.backward, f1, f0, {1920, 1080}, ois);
  EXPECT_NEAR(interior_mean(f.forward)[0], 0.0, 0.3);
  EXPECT_NEAR(interior_mean(f.forward)[1], 0.0, 0.3);
  EXPECT_NEAR(interior_mean(f.backward)[0], 0.0, 0.3);
  EXPECT_NEAR(interior_mean(f.backward)[1], 0.0, 0.3);
}

TEST(FlowEstimator, BadInputIsRefused) {
  EXPECT_THROW(FlowEstimator({8, 8}), std::invalid_argument);
  EXPECT_THROW(parse_flow_preset("slow"), std::invalid_argument);
  EXPECT_EQ(parse_flow_preset("MEDIUM"), FlowPreset::kMedium);
  FlowEstimator est;
  EXPECT_THROW(est.compute(cv::Mat(), cv::Mat()), std::invalid_argument);
  cv::Mat flow(10, 10, CV_32FC1);
  EXPECT_THROW(remove_ois_motion(flow, {}, {}, {100, 100}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::video
