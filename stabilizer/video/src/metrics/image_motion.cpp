#include "dvs/video/image_motion.hpp"

#include "dvs/video/recording_sync.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace dvs::video {
namespace {

// Gaussian low-pass of a series (edges renormalized).
std::vector<double> lowpass(const std::vector<double>& x, double sigma) {
  const int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> out(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    double s = 0.0;
    double w = 0.0;
    for (int k = -r; k <= r; ++k) {
      const long j = static_cast<long>(i) + k;
      if (j < 0 || j >= static_cast<long>(x.size())) {
        continue;
      }
      const double g = std::exp(-0.5 * k * k / (sigma * sigma));
      s += g * x[static_cast<std::size_t>(j)];
      w += g;
    }
    out[i] = s / w;
  }
  return out;
}

}  // namespace

ImageMotion measure_image_motion(const VideoSource& video, const ImageMotionOptions& o) {
  VideoReader reader(video);
  const double fps = reader.info().fps > 0 ? reader.info().fps : 30.0;
  cv::Mat frame, gray, prev;
  // Per pair: displacement (x, y) of the 5 reference points.
  std::vector<std::array<double, 10>> motion;
  std::vector<bool> ok;
  double scale = 1.0;
  std::vector<cv::Point2f> refs;
  TrackOptions tracks;  // OpenCV's default 21x21 window and 3 levels, no border check
  tracks.border_px = -1;
  tracks.min_distance_px = 8.0;
  long frames = 0;
  while (reader.read(frame)) {
    if (o.max_frames >= 0 && frames >= o.max_frames) {
      break;
    }
    ++frames;
    scale = std::min(1.0, static_cast<double>(o.analysis_width) / frame.cols);
    cv::Mat small;
    cv::resize(frame, small, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
    if (refs.empty()) {
      const float w = static_cast<float>(gray.cols - 1);
      const float h = static_cast<float>(gray.rows - 1);
      refs = {{0.5f * w, 0.5f * h}, {0, 0}, {w, 0}, {0, h}, {w, h}};
    }
    if (!prev.empty()) {
      std::vector<cv::Point2f> a;
      cv::goodFeaturesToTrack(prev, a, o.max_corners, tracks.quality, tracks.min_distance_px);
      std::array<double, 10> m{};
      bool fitted = false;
      if (a.size() >= 8) {
        std::vector<cv::Point2f> pa, pb;
        track_corners(prev, gray, a, tracks, pa, pb);
        if (pa.size() >= 6) {
          const cv::Mat s = cv::estimateAffinePartial2D(pa, pb, cv::noArray(), cv::RANSAC, 1.0);
          if (!s.empty()) {
            for (std::size_t k = 0; k < refs.size(); ++k) {
              const double x = refs[k].x;
              const double y = refs[k].y;
              const double nx =
                  s.at<double>(0, 0) * x + s.at<double>(0, 1) * y + s.at<double>(0, 2);
              const double ny =
                  s.at<double>(1, 0) * x + s.at<double>(1, 1) * y + s.at<double>(1, 2);
              m[2 * k] = nx - x;
              m[2 * k + 1] = ny - y;
            }
            fitted = true;
          }
        }
      }
      motion.push_back(m);
      ok.push_back(fitted);
    }
    std::swap(prev, gray);
  }
  if (motion.size() < 2) {
    throw VideoError(video.describe() + ": fewer than 3 frames to measure image motion on");
  }
  ImageMotion out;
  out.pairs = static_cast<long>(motion.size());
  // In analysis-frame pixels (at most analysis_width wide), divided by pixel_scale.
  const double to_px = 1.0 / o.pixel_scale;
  double sum_sq = 0.0;
  long n_sq = 0;
  for (int c = 0; c < 10; ++c) {
    std::vector<double> x(motion.size());
    for (std::size_t i = 0; i < motion.size(); ++i) {
      x[i] = motion[i][static_cast<std::size_t>(c)] * to_px;
    }
    const std::vector<double> lo = lowpass(x, o.lowpass_sigma_s * fps);
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (ok[i]) {
        sum_sq += (x[i] - lo[i]) * (x[i] - lo[i]);
        ++n_sq;
      }
    }
  }
  std::vector<double> valid;
  for (std::size_t i = 0; i < motion.size(); ++i) {
    double s = 0.0;
    for (int k = 0; k < 5; ++k) {
      s += std::hypot(motion[i][static_cast<std::size_t>(2 * k)],
                      motion[i][static_cast<std::size_t>(2 * k + 1)]);
    }
    out.per_pair_px.push_back(s / 5.0 * to_px);
    if (ok[i]) {
      valid.push_back(out.per_pair_px.back());
    } else {
      ++out.failed_pairs;
    }
  }
  if (valid.empty()) {
    throw VideoError(video.describe() + ": no frame pair had enough tracked corners to measure");
  }
  out.hf_rms_px = std::sqrt(sum_sq / static_cast<double>(std::max<long>(1, n_sq)));
  std::nth_element(valid.begin(), valid.begin() + static_cast<long>(valid.size() / 2), valid.end());
  out.median_px = valid[valid.size() / 2];
  return out;
}

}  // namespace dvs::video
