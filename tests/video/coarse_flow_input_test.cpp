// CoarseFlowInput (the model's flow input straight from DIS's finest level) against the two
// steps it folds together, cv::resize's bilinear upsampling and model::flow_input, on random
// and real flows, and FlowFeatures's stream (which takes it without OIS) against OpenCV's own
// full-size DIS followed by flow_input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>
#include <string>
#include <vector>

#include "dvs/core/model/stab_model.hpp"
#include "dvs/video/coarse_flow_input.hpp"
#include "dvs/video/flow_features.hpp"
#include "dvs/video/video_io.hpp"

namespace dvs::video {
namespace {

// A smooth random flow plus per-pixel noise, in pixels of its own size.
cv::Mat random_flow(cv::Size size, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  cv::Mat coarse(4, 4, CV_32FC2), flow, noise(size, CV_32FC2);
  for (auto it = coarse.begin<cv::Vec2f>(); it != coarse.end<cv::Vec2f>(); ++it)
    *it = cv::Vec2f(3 * n(rng), 3 * n(rng));
  cv::resize(coarse, flow, size, 0, 0, cv::INTER_CUBIC);
  for (auto it = noise.begin<cv::Vec2f>(); it != noise.end<cv::Vec2f>(); ++it)
    *it = cv::Vec2f(0.3f * n(rng), 0.3f * n(rng));
  return flow + noise;
}

// Largest difference over the largest value: the reference sums floats, the fold doubles.
double relative_gap(const std::vector<float>& a, const std::vector<float>& b) {
  double gap = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    gap = std::max(gap, static_cast<double>(std::abs(a[i] - b[i])));
    scale = std::max(scale, static_cast<double>(std::abs(b[i])));
  }
  return gap / scale;
}

struct Chain {
  cv::Size coarse, working, model;
  int shift;
};
// The 60x34 and 120x68 models at ultrafast / fast (finest level a quarter), medium (a half), a
// working height 2^shift does not divide (DIS's 270 rows: 67 finest rows), and odd small ones.
const Chain kChains[] = {
    {{120, 68}, {480, 272}, {60, 34}, 2},  {{120, 68}, {480, 272}, {120, 68}, 2},
    {{240, 136}, {480, 272}, {60, 34}, 1}, {{120, 67}, {480, 270}, {80, 45}, 2},
    {{13, 7}, {52, 28}, {13, 7}, 2},       {{5, 9}, {40, 72}, {4, 6}, 3}};

TEST(CoarseFlowInput, IsTheUpsamplingThenTheBlockMeans) {
  for (const Chain& c : kChains) {
    CoarseFlowInput fold(c.coarse, c.working, c.model, c.shift);
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const cv::Mat fw = random_flow(c.coarse, seed), bw = random_flow(c.coarse, seed + 10);
      std::vector<float> got(4 * c.model.area()), want(got.size());
      fold.apply(fw, bw, got);
      fold.apply_reference(fw, bw, want);
      EXPECT_LT(relative_gap(got, want), 2e-6)
          << c.coarse << " -> " << c.working << " -> " << c.model << ", seed " << seed;
    }
  }
}

TEST(CoarseFlowInput, NonFiniteSamplesCountAsZeroMotion) {
  const Chain& c = kChains[0];
  CoarseFlowInput fold(c.coarse, c.working, c.model, c.shift);
  cv::Mat fw = random_flow(c.coarse, 4), bw = random_flow(c.coarse, 5);
  cv::Mat fw_zeroed = fw.clone();
  fw.at<cv::Vec2f>(10, 20) = cv::Vec2f(std::numeric_limits<float>::quiet_NaN(), 2e9f);
  fw_zeroed.at<cv::Vec2f>(10, 20) = cv::Vec2f(0.0f, 0.0f);
  std::vector<float> got(4 * c.model.area()), want(got.size());
  fold.apply(fw, bw, got);
  fold.apply(fw_zeroed, bw, want);
  EXPECT_EQ(got, want);
}

TEST(CoarseFlowInput, BadInputIsRefused) {
  EXPECT_THROW(CoarseFlowInput({120, 68}, {40, 20}, {60, 34}, 2), std::invalid_argument);
  EXPECT_THROW(CoarseFlowInput({120, 68}, {480, 272}, {60, 34}, -1), std::invalid_argument);
  CoarseFlowInput fold({120, 68}, {480, 272}, {60, 34}, 2);
  const cv::Mat flow = random_flow({120, 68}, 1);
  std::vector<float> small(10), out(4 * 60 * 34);
  EXPECT_THROW(fold.apply(flow, flow, small), std::invalid_argument);
  EXPECT_THROW(fold.apply(random_flow({121, 68}, 1), flow, out), std::invalid_argument);
}

// FlowFeatures's stream, no OIS, against OpenCV's DIS at the working size and flow_input.
TEST(CoarseFlowInput, FlowFeaturesMatchFullSizeDisThenFlowInput) {
  const std::string clip = std::string(DVS_TEST_DATA_DIR) + "/phone-sample/sample.mp4";
  VideoReader reader(clip);
  cv::Mat frame;
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 5 && reader.read(frame); ++k)
    frames.push_back(frame.clone());
  ASSERT_EQ(frames.size(), 5u);
  const std::pair<FlowPreset, int> presets[] = {
      {FlowPreset::kUltrafast, cv::DISOpticalFlow::PRESET_ULTRAFAST},
      {FlowPreset::kMedium, cv::DISOpticalFlow::PRESET_MEDIUM}};
  for (const auto& [preset, cv_preset] : presets) {
    for (const cv::Size model : {cv::Size(60, 34), cv::Size(120, 68)}) {
      FlowFeatures features({model.width, model.height, 480, preset}, frames[0].size(), {});
      const cv::Size working = features.dis_working_size();
      cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(cv_preset);
      cv::Mat prev;
      std::vector<float> got(features.input_size()), want(got.size());
      for (std::size_t k = 0; k < frames.size(); ++k) {
        cv::Mat small, gray;
        cv::resize(frames[k], small, working, 0, 0, cv::INTER_AREA);
        cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
        core::FrameTiming timing;
        timing.t_start_ns = static_cast<core::TimeNs>(k) * 33'000'000;
        const bool have = features.push(frames[k], timing, got);
        ASSERT_EQ(have, k > 0);
        if (have) {
          cv::Mat fw, bw;
          dis->calc(prev, gray, fw);
          dis->calc(gray, prev, bw);
          const std::size_t n = fw.total() * 2;
          core::model::flow_input({fw.ptr<float>(), n}, {bw.ptr<float>(), n}, working.width,
                                  working.height, model.width, model.height, want);
          EXPECT_LT(relative_gap(got, want), 2e-6)
              << "preset " << static_cast<int>(preset) << ", model " << model << ", pair " << k;
        }
        prev = gray;
      }
    }
  }
}

}  // namespace
}  // namespace dvs::video
