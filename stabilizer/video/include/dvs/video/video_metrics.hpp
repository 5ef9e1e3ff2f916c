#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "dvs/video/frame_matcher.hpp"
#include "dvs/video/homography_metrics.hpp"

namespace dvs::video {

struct EvalOptions {
  int work_width = 640;  // frames are converted to gray and resized to this width
  MatcherOptions matcher;
  int correlation_patch = 32;
  long max_frames = 0;  // 0 = all
  // Stability is computed per run of consecutive matched output pairs at least this long, then
  // averaged weighted by length, so that a failed pair never injects a made-up motion.
  int min_stability_run = 12;
};

struct FrameEval {
  bool matched = false;       // input k -> output k
  bool pair_matched = false;  // output k -> output k+1 (false for the last frame)
  int inliers = 0;
  double distortion = 0.0;   // singular value ratio of H(in->out)
  double scale = 0.0;        // scale of H(in->out)
  double correlation = 0.0;  // patch NCC of warped input vs output
  cv::Matx33d in_to_out = cv::Matx33d::eye();
  cv::Matx33d to_next = cv::Matx33d::eye();
};

struct EvalResult {
  long frames = 0;
  long frames_failed = 0;  // input->output homography could not be fitted
  long pairs_failed = 0;   // output->next output homography could not be fitted
  double distortion_mean = 0.0;
  double distortion_min = 0.0;  // the literature's score: the worst frame
  double fov_ratio = 0.0;       // mean of 1 / scale: the part of the input's field of view kept
  StabilityScore stability;
  double correlation = 0.0;  // mean over the matched frames
  double seconds = 0.0;      // wall time of the evaluation
  int output_width = 0;      // the output video's size (evaluate_videos sets it)
  int output_height = 0;
  std::vector<FrameEval> per_frame;
};

// The metrics of docs/architecture.md §7 from an input video and its stabilized output (same frame
// count; the shorter length is used and reported). Throws VideoError for unreadable files.
EvalResult evaluate_videos(const std::filesystem::path& input, const std::filesystem::path& output,
                           const EvalOptions& options = {});

// The same from frames already in memory (BGR or gray, any size; resized to work_width).
class SequenceEvaluator {
 public:
  explicit SequenceEvaluator(EvalOptions options = {});
  void add(const cv::Mat& input_frame, const cv::Mat& output_frame);
  EvalResult finish();

 private:
  cv::Mat to_work_gray(const cv::Mat& frame) const;

  EvalOptions options_;
  FrameMatcher matcher_;
  Features prev_out_;
  bool have_prev_ = false;
  EvalResult result_;
};

}  // namespace dvs::video
