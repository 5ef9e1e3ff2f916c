#include "dvs/video/path_metrics.hpp"

#include <Eigen/LU>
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

StabilityScore path_stability(const core::smoothing::PosePath& camera, double focal_px,
                              double width, double height) {
  if (camera.size() < 2) {
    throw std::invalid_argument("path stability needs at least two poses");
  }
  if (!(focal_px > 0.0) || !(width > 0.0) || !(height > 0.0)) {
    throw std::invalid_argument("path stability needs a positive focal length and frame size");
  }
  Eigen::Matrix3d k;
  k << focal_px, 0.0, 0.5 * width, 0.0, focal_px, 0.5 * height, 0.0, 0.0, 1.0;
  const Eigen::Matrix3d k_inv = k.inverse();
  std::vector<cv::Matx33d> pairs;
  pairs.reserve(camera.size() - 1);
  // Poses are world -> camera, so output k's pixel p maps to K R(k+1) R(k)ᵀ K⁻¹ p in output k+1:
  // the direction dvs_eval measures (frame k to frame k+1).
  for (std::size_t i = 0; i + 1 < camera.size(); ++i) {
    const Eigen::Matrix3d h = k * core::to_rotation_matrix(camera.q[i + 1]) *
                              core::to_rotation_matrix(camera.q[i]).transpose() * k_inv;
    cv::Matx33d m;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        m(r, c) = h(r, c);
      }
    }
    pairs.push_back(m);
  }
  return stability_from_pairs(pairs);
}

}  // namespace dvs::video
