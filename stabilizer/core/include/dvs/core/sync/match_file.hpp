#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/sensors/sensor_log_builder.hpp"
#include "dvs/core/sync/time_sync.hpp"

namespace dvs::core {

// Point correspondences between frames, as text (tools/dvs_sync writes it, tests read it):
//   dvs-matches,1
//   frame_a,frame_b,xa,ya,xb,yb      one line per point; frames are the caller's numbers
//                                    (e.g. frame file numbers), pixels x right, y down
// '#' starts a comment. Lines of one pair must be contiguous.
struct MatchRow {
  std::int64_t frame_a = 0;
  std::int64_t frame_b = 0;
  double xa = 0, ya = 0, xb = 0, yb = 0;
};

std::vector<MatchRow> parse_match_text(std::string_view text, const std::string& name);
std::vector<MatchRow> read_match_file(const std::string& path, const SensorLimits& limits = {});
std::string format_match_text(const std::vector<MatchRow>& rows);
// Written through dvs/core/io/output_file.hpp (temporary name, renamed when complete).
void write_match_file(const std::string& path, const std::vector<MatchRow>& rows, Overwrite policy);

// A sync problem from a log and match rows: frame number N is log.frames[N + row_shift]. Pairs
// whose frames fall outside the log are left out. Needs log.intrinsics.
SyncProblem make_sync_problem(const SensorLog& log, const std::vector<MatchRow>& rows,
                              std::int64_t row_shift);

}  // namespace dvs::core
