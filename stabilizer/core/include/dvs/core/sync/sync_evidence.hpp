#pragma once

#include <string>

#include "dvs/core/sync/time_sync.hpp"

namespace dvs::core {

// Whether a time sync measured anything. estimate_time_sync always returns its best offset and
// map, even where the cost is flat: a static scene (every map ties at 0 px), a gyro of noise
// only (no map explains the motion), a minimum on the edge of the search (an offset outside it).
// Such a result is a guess, and no tool may write or apply it.
struct SyncEvidenceLimits {
  // The median image motion between the tracked frames (no-rotation residual) must reach this:
  // below it there is no motion to fit (tracking noise is about 0.1 px).
  double min_motion_px = 0.25;
  // The fit's median residual at most this fraction of the no-rotation residual: the gyro must
  // explain at least 30% of the image motion. Measured: informative real clips 0.08 (oracle
  // clip), 0.48-0.49 (both phone captures); a gyro of noise 1.00; a fit on the wrong side of a
  // search that missed the true offset 0.75; karma.mp4, whose gimbal-steadied picture the
  // biased pitch and roll columns do not explain, 0.81.
  double max_residual_ratio = 0.7;
  // With an axis search, the runner-up map's coarse cost at least this fraction above the best's
  // (tied maps: the clip's motion does not determine the axes). Measured: informative clips 50%
  // and more; a gyro of noise 0.04%; the missed offset 1.7%; karma.mp4 0.1-1.5% (its best map
  // changes with the frames chosen).
  double min_map_gap = 0.10;
  // The offset must lie inside the searched range by this fraction of its width: a minimum
  // closer to the edge is where a cost still falling beyond it stops (a clock 300 ms off searched
  // within +-200 ms gave 193 ms, with the wrong axes).
  double edge_fraction = 0.05;
};

struct SyncEvidence {
  bool informative = false;
  // Empty when informative; else every test that failed: what was measured, against which limit.
  std::string reason;
};

// Judges `result` (of estimate_time_sync under `options`): motion, improvement over no rotation,
// the gap to the second-best axis map (when maps were searched), and an offset at or beyond the
// edge of the search range.
SyncEvidence judge_sync(const SyncResult& result, const SyncOptions& options,
                        const SyncEvidenceLimits& limits = {});

}  // namespace dvs::core
