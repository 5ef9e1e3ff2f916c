#include "dvs/core/sync/sync_evidence.hpp"

#include <algorithm>
#include <cstdio>
#include <vector>

namespace dvs::core {
namespace {

std::string fmt(const char* format, double a, double b, double c = 0.0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace

SyncEvidence judge_sync(const SyncResult& r, const SyncOptions& o, const SyncEvidenceLimits& l) {
  // Every test that fails is named: a user fixing one should not meet the next only on a rerun.
  std::vector<std::string> reasons;
  if (!(r.median_px_no_rotation >= l.min_motion_px)) {
    reasons.push_back(
        fmt("the picture barely moves (median %.3f px between tracked frames, need %.2f px): a "
            "static scene says nothing about the offset or the axes",
            r.median_px_no_rotation, l.min_motion_px));
  } else if (!(r.median_px <= l.max_residual_ratio * r.median_px_no_rotation)) {
    reasons.push_back(
        fmt("the gyro does not explain the image motion (median %.3f px left after the fit of %.3f "
            "px with no rotation at all; the fit must leave at most %.0f%%): a gyro of noise, "
            "another clip's, or motion the picture does not show",
            r.median_px, r.median_px_no_rotation, 100.0 * l.max_residual_ratio));
  }
  if (r.axis_map_costs.size() > 1) {
    std::vector<double> c = r.axis_map_costs;
    std::partial_sort(c.begin(), c.begin() + 2, c.end());
    if (!(c[1] >= (1.0 + l.min_map_gap) * c[0]) || !(c[1] > c[0])) {  // 0 = 0 ties too
      reasons.push_back(
          fmt("the best axis maps tie (coarse cost %.4f against %.4f for the runner-up, need "
              "%.0f%% apart): the clip's motion does not determine the axes (give them with "
              "--axes)",
              c[0], c[1], 100.0 * l.min_map_gap));
    }
  }
  const double margin = l.edge_fraction * static_cast<double>(o.offset_max_ns - o.offset_min_ns);
  const double offset = static_cast<double>(r.offset_ns);
  if (r.offset_at_search_edge || !(offset >= static_cast<double>(o.offset_min_ns) + margin) ||
      !(offset <= static_cast<double>(o.offset_max_ns) - margin)) {
    reasons.push_back(
        fmt("the best offset lies at the edge of the search (sensor time %+.3f ms, within %.0f ms "
            "of the +-%.0f ms searched): the true one may lie beyond it (widen the search) or the "
            "cost has no minimum",
            -offset / 1e6, margin / 1e6,
            static_cast<double>(std::max(-o.offset_min_ns, o.offset_max_ns)) / 1e6));
  }
  SyncEvidence e;
  e.informative = reasons.empty();
  for (const std::string& why : reasons) {
    e.reason += (e.reason.empty() ? "" : "; and ") + why;
  }
  return e;
}

}  // namespace dvs::core
