#include "dvs/video/path_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace dvs::video {

using core::smoothing::rotation_log;

PathResidual path_residual(const core::smoothing::PosePath& camera,
                           const core::smoothing::PosePath& truth,
                           const PathResidualOptions& options) {
  if (camera.empty() || truth.empty()) {
    throw std::invalid_argument("path residual needs two non-empty paths");
  }
  const std::size_t n = camera.size();
  std::vector<Eigen::Vector3d> e(n);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    e[k] = rotation_log(camera.q[k] * core::conjugate(truth.at(camera.t_ns[k])));
    mean += e[k];
  }
  mean /= static_cast<double>(n);
  PathResidual r;
  r.frames = static_cast<long>(n);
  constexpr double kDeg = 180.0 / M_PI;
  double sq = 0.0, hf_sq = 0.0;
  const core::TimeNs half = options.highpass_window_ns / 2;
  std::size_t lo = 0, hi = 0;
  Eigen::Vector3d window_sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const double a = (e[k] - mean).norm();
    sq += a * a;
    r.max_deg = std::max(r.max_deg, a * kDeg);
    // Sliding window [lo, hi) of samples within +-half of t_k.
    while (hi < n && camera.t_ns[hi] <= camera.t_ns[k] + half) {
      window_sum += e[hi++];
    }
    while (camera.t_ns[lo] < camera.t_ns[k] - half) {
      window_sum -= e[lo++];
    }
    const Eigen::Vector3d slow = window_sum / static_cast<double>(hi - lo);
    const double h = (e[k] - slow).norm();
    hf_sq += h * h;
    r.hf_max_deg = std::max(r.hf_max_deg, h * kDeg);
  }
  r.rms_deg = std::sqrt(sq / static_cast<double>(n)) * kDeg;
  r.hf_rms_deg = std::sqrt(hf_sq / static_cast<double>(n)) * kDeg;
  r.hf_rms_px = r.hf_rms_deg / kDeg * options.focal_px;
  return r;
}

}  // namespace dvs::video
