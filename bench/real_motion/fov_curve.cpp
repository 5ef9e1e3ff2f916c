#include "fov_curve.hpp"

#include <algorithm>
#include <cmath>

namespace dvs::bench_rm {

double value_at_fov(std::vector<std::pair<double, double>> pts, double fov) {
  std::sort(pts.begin(), pts.end());
  if (!pts.empty() && fov <= pts.front().first) {
    return pts.front().second;
  }
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (pts[i - 1].first <= fov && fov <= pts[i].first && pts[i].first > pts[i - 1].first) {
      const double a = (fov - pts[i - 1].first) / (pts[i].first - pts[i - 1].first);
      return pts[i - 1].second + a * (pts[i].second - pts[i - 1].second);
    }
  }
  return std::nan("");
}

}  // namespace dvs::bench_rm
