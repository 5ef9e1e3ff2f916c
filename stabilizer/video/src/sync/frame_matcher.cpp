#include "dvs/video/frame_matcher.hpp"

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace dvs::video {

FrameMatcher::FrameMatcher(MatcherOptions options)
    : options_(options), sift_(cv::SIFT::create(options.max_features)), matcher_(cv::NORM_L2) {}

Features FrameMatcher::detect(const cv::Mat& gray) {
  Features f;
  sift_->detectAndCompute(gray, cv::noArray(), f.keypoints, f.descriptors);
  return f;
}

std::optional<HomographyFit> FrameMatcher::fit(const Features& a, const Features& b) {
  if (a.keypoints.size() < 4 || b.keypoints.size() < 2 || a.descriptors.empty() ||
      b.descriptors.empty()) {
    return std::nullopt;
  }
  std::vector<std::vector<cv::DMatch>> knn;
  matcher_.knnMatch(a.descriptors, b.descriptors, knn, 2);
  std::vector<cv::Point2f> pa, pb;
  for (const auto& m : knn) {
    if (m.size() == 2 && m[0].distance < options_.ratio * m[1].distance) {
      pa.push_back(a.keypoints[m[0].queryIdx].pt);
      pb.push_back(b.keypoints[m[0].trainIdx].pt);
    }
  }
  HomographyFit fit;
  fit.matches = static_cast<int>(pa.size());
  if (fit.matches < std::max(4, options_.min_inliers)) {
    return std::nullopt;
  }
  std::vector<unsigned char> mask;
  const cv::Mat h = cv::findHomography(pa, pb, cv::RANSAC, options_.ransac_px, mask, 2000, 0.995);
  if (h.empty()) {
    return std::nullopt;
  }
  for (unsigned char m : mask) {
    fit.inliers += m != 0;
  }
  if (fit.inliers < options_.min_inliers) {
    return std::nullopt;
  }
  fit.h = cv::Matx33d(h);
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(fit.h.val[i])) {
      return std::nullopt;
    }
  }
  return fit;
}

double patch_correlation(const cv::Mat& input_gray, const cv::Mat& output_gray,
                         const cv::Matx33d& input_to_output, int patch) {
  cv::Mat warped, valid;
  cv::warpPerspective(input_gray, warped, input_to_output, output_gray.size(), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, 0);
  cv::Mat ones(input_gray.size(), CV_8U, cv::Scalar(255));
  cv::warpPerspective(ones, valid, input_to_output, output_gray.size(), cv::INTER_NEAREST,
                      cv::BORDER_CONSTANT, 0);
  double sum = 0.0;
  int count = 0;
  for (int y = 0; y + patch <= output_gray.rows; y += patch) {
    for (int x = 0; x + patch <= output_gray.cols; x += patch) {
      const cv::Rect r(x, y, patch, patch);
      if (cv::countNonZero(valid(r)) != patch * patch) {
        continue;
      }
      cv::Scalar ma, sa, mb, sb;
      cv::meanStdDev(warped(r), ma, sa);
      cv::meanStdDev(output_gray(r), mb, sb);
      if (sa[0] < 2.0 || sb[0] < 2.0) {
        continue;  // flat patches carry no correlation signal
      }
      cv::Mat fa, fb;
      warped(r).convertTo(fa, CV_64F, 1.0, -ma[0]);
      output_gray(r).convertTo(fb, CV_64F, 1.0, -mb[0]);
      sum += fa.dot(fb) / (static_cast<double>(patch) * patch * sa[0] * sb[0]);
      ++count;
    }
  }
  return count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace dvs::video
