#include "dvs/video/run_time_sync.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "dvs/video/video_io.hpp"

namespace dvs::video {

core::SyncResult estimate_video_time_offset(const VideoSource& video, const core::SensorLog& log,
                                            const AutoSyncOptions& options) {
  if (!log.intrinsics) {
    throw std::runtime_error(log.source + ": time sync needs intrinsics");
  }
  VideoReader reader(video);
  const int w = reader.info().width;
  const int h = reader.info().height;
  core::SyncProblem problem;
  problem.gyro = log.gyro;
  problem.intrinsics = log.intrinsics->scaled_to(w, h);
  const std::size_t n =
      std::min<std::size_t>(log.frames.size(), static_cast<std::size_t>(options.max_frames));
  problem.frames.assign(log.frames.begin(), log.frames.begin() + static_cast<long>(n));
  cv::Mat frame, gray, prev;
  std::size_t points = 0;
  for (std::size_t k = 0; k < n && reader.read(frame); ++k) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    if (k > 0) {
      std::vector<cv::Point2f> a, b, back;
      cv::goodFeaturesToTrack(prev, a, options.max_corners, 0.01, 10.0);
      if (!a.empty()) {
        std::vector<unsigned char> ok_f, ok_b;
        std::vector<float> err;
        cv::calcOpticalFlowPyrLK(prev, gray, a, b, ok_f, err);
        cv::calcOpticalFlowPyrLK(gray, prev, b, back, ok_b, err);
        core::FramePairMatches pair;
        pair.frame_a = k - 1;
        pair.frame_b = k;
        for (std::size_t i = 0; i < a.size(); ++i) {
          const cv::Point2f d = back[i] - a[i];
          if (ok_f[i] && ok_b[i] && d.dot(d) <= options.max_fb_error_px * options.max_fb_error_px) {
            pair.points.push_back({{a[i].x, a[i].y}, {b[i].x, b[i].y}, {}, {}});
          }
        }
        points += pair.points.size();
        if (!pair.points.empty())
          problem.pairs.push_back(std::move(pair));
      }
    }
    std::swap(prev, gray);
  }
  if (points < 50) {
    throw std::runtime_error(video.describe() + ": only " + std::to_string(points) +
                             " points could be tracked for the time sync (need 50)");
  }
  core::SyncOptions so;
  so.offset_min_ns = -options.search_ns;
  so.offset_max_ns = options.search_ns;
  return core::estimate_time_sync(problem, so);
}

}  // namespace dvs::video
