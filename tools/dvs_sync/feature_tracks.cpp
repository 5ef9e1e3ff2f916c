#include "feature_tracks.hpp"

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <stdexcept>

namespace dvs::tools {
namespace {

std::string frame_path(const std::string& pattern, std::int64_t n) {
  std::vector<char> buf(pattern.size() + 32);
  std::snprintf(buf.data(), buf.size(), pattern.c_str(), static_cast<int>(n));
  return buf.data();
}

cv::Mat read_gray(const std::string& path) {
  cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (img.empty()) {
    throw std::runtime_error(path + ": expected a readable image (missing or not an image)");
  }
  return img;
}

}  // namespace

std::vector<core::MatchRow> track_frame_files(const std::string& pattern, std::int64_t first,
                                              std::int64_t last, const TrackOptions& o) {
  std::vector<core::MatchRow> rows;
  cv::Mat prev = read_gray(frame_path(pattern, first));
  for (std::int64_t n = first; n < last; ++n) {
    cv::Mat next = read_gray(frame_path(pattern, n + 1));
    if (next.size() != prev.size()) {
      throw std::runtime_error(frame_path(pattern, n + 1) + ": expected the size of frame " +
                               std::to_string(n));
    }
    std::vector<cv::Point2f> a;
    cv::goodFeaturesToTrack(prev, a, o.max_corners, o.quality, o.min_distance_px);
    if (!a.empty()) {
      std::vector<cv::Point2f> b;
      std::vector<cv::Point2f> back;
      std::vector<unsigned char> ok_f;
      std::vector<unsigned char> ok_b;
      std::vector<float> err;
      const cv::Size win(o.window_px, o.window_px);
      cv::calcOpticalFlowPyrLK(prev, next, a, b, ok_f, err, win, o.pyramid_levels);
      cv::calcOpticalFlowPyrLK(next, prev, b, back, ok_b, err, win, o.pyramid_levels);
      const auto inside = [&](const cv::Point2f& p) {
        return p.x >= o.border_px && p.y >= o.border_px && p.x < prev.cols - o.border_px &&
               p.y < prev.rows - o.border_px;
      };
      for (std::size_t i = 0; i < a.size(); ++i) {
        const cv::Point2f d = back[i] - a[i];
        if (ok_f[i] && ok_b[i] && inside(b[i]) &&
            std::hypot(d.x, d.y) <= o.max_forward_backward_px) {
          rows.push_back({n, n + 1, a[i].x, a[i].y, b[i].x, b[i].y});
        }
      }
    }
    prev = next;
  }
  return rows;
}

}  // namespace dvs::tools
