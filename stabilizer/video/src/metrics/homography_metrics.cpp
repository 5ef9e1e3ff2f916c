#include "dvs/video/homography_metrics.hpp"

#include <cmath>
#include <limits>
#include <numeric>

namespace dvs::video {

namespace {
cv::Matx33d normalized(const cv::Matx33d& h) {
  const double s = h(2, 2);
  return std::abs(s) > 1e-12 ? h * (1.0 / s) : h;
}
}  // namespace

double homography_distortion(const cv::Matx33d& h_in) {
  const cv::Matx33d h = normalized(h_in);
  // Closed form singular values of [[a b][c d]].
  const double a = h(0, 0), b = h(0, 1), c = h(1, 0), d = h(1, 1);
  const double s1 = a * a + b * b + c * c + d * d;
  const double det = a * d - b * c;
  const double disc = std::sqrt(std::max(0.0, s1 * s1 - 4.0 * det * det));
  const double smax = std::sqrt(0.5 * (s1 + disc));
  const double smin = std::sqrt(std::max(0.0, 0.5 * (s1 - disc)));
  return smax > 0.0 ? smin / smax : 0.0;
}

double homography_scale(const cv::Matx33d& h_in) {
  const cv::Matx33d h = normalized(h_in);
  return std::sqrt(std::abs(h(0, 0) * h(1, 1) - h(0, 1) * h(1, 0)));
}

double homography_rotation(const cv::Matx33d& h_in) {
  const cv::Matx33d h = normalized(h_in);
  return std::atan2(h(1, 0) - h(0, 1), h(0, 0) + h(1, 1));
}

double low_frequency_energy_ratio(const std::vector<double>& series, int bins) {
  const int n = static_cast<int>(series.size());
  const int half = n / 2;
  if (bins < 1 || half < bins + 1) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const double mean = std::accumulate(series.begin(), series.end(), 0.0) / n;
  double low = 0.0;
  double total = 0.0;
  // A direct DFT: the series are a few thousand samples at most and this runs once per clip.
  for (int k = 1; k <= half; ++k) {
    double re = 0.0;
    double im = 0.0;
    const double w = -2.0 * M_PI * k / n;
    for (int t = 0; t < n; ++t) {
      const double v = series[t] - mean;
      re += v * std::cos(w * t);
      im += v * std::sin(w * t);
    }
    const double e = re * re + im * im;
    total += e;
    if (k <= bins) {
      low += e;
    }
  }
  // A perfectly still path has no non-DC energy at all: call that perfectly stable.
  return total > 1e-18 ? low / total : 1.0;
}

StabilityScore stability_from_pairs(const std::vector<cv::Matx33d>& consecutive) {
  std::vector<double> tx, ty, rot;
  cv::Matx33d p = cv::Matx33d::eye();
  tx.push_back(0.0);
  ty.push_back(0.0);
  rot.push_back(0.0);
  double unwrapped = 0.0;
  double previous = 0.0;
  for (const auto& h : consecutive) {
    p = normalized(h * p);
    tx.push_back(p(0, 2));
    ty.push_back(p(1, 2));
    const double a = homography_rotation(p);
    double d = a - previous;
    d = std::remainder(d, 2.0 * M_PI);
    unwrapped += d;
    previous = a;
    rot.push_back(unwrapped);
  }
  StabilityScore s;
  s.translation = 0.5 * (low_frequency_energy_ratio(tx) + low_frequency_energy_ratio(ty));
  s.rotation = low_frequency_energy_ratio(rot);
  s.combined = 0.5 * (s.translation + s.rotation);
  return s;
}

}  // namespace dvs::video
