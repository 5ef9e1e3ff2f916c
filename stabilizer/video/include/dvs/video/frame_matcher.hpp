#pragma once

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <optional>
#include <vector>

namespace dvs::video {

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
};

struct MatcherOptions {
  double ratio = 0.7;       // Lowe's ratio test
  int max_features = 1000;  // SIFT keeps the strongest; 0 = all
  double ransac_px = 3.0;   // RANSAC reprojection threshold, pixels of the matching image
  int min_inliers = 12;     // fewer inliers = matching failed
};

struct HomographyFit {
  cv::Matx33d h = cv::Matx33d::eye();  // maps points of the first image to the second
  int matches = 0;                     // after the ratio test
  int inliers = 0;
};

// SIFT features, ratio-tested brute-force matches and a RANSAC homography between two gray
// images. Stateless apart from the OpenCV objects, which are reused.
class FrameMatcher {
 public:
  explicit FrameMatcher(MatcherOptions options = {});
  Features detect(const cv::Mat& gray);
  // The homography from a to b, or nothing when too few matches survive (never a stale guess).
  std::optional<HomographyFit> fit(const Features& a, const Features& b);

 private:
  MatcherOptions options_;
  cv::Ptr<cv::SIFT> sift_;
  cv::BFMatcher matcher_;
};

// Mean normalized cross-correlation of square patches between `output` and `input` warped into
// the output by `input_to_output`, over the patches that lie fully inside the warped input and
// have texture. NaN when no patch qualifies.
double patch_correlation(const cv::Mat& input_gray, const cv::Mat& output_gray,
                         const cv::Matx33d& input_to_output, int patch = 32);

}  // namespace dvs::video
