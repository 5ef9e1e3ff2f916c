#include "dvs/core/sync/match_file.hpp"

#include <cstdio>
#include <fstream>
#include <set>
#include <stdexcept>
#include <utility>

#include "dvs/core/sensors/text_fields.hpp"

namespace dvs::core {

std::vector<MatchRow> parse_match_text(std::string_view text, const std::string& name) {
  std::vector<MatchRow> rows;
  bool magic = false;
  std::set<std::pair<std::int64_t, std::int64_t>> closed;  // pairs already finished
  for_each_line_in(text, [&](std::string_view line, std::size_t n) {
    const LineRef at{&name, n};
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') {
      return;
    }
    const auto f = split_fields(t, ',');
    if (!magic) {
      if (f.size() != 2 || f[0] != "dvs-matches" || f[1] != "1") {
        throw_format_error(at, "the first record 'dvs-matches,1'", quote_field(t));
      }
      magic = true;
      return;
    }
    if (f.size() != 6) {
      throw_format_error(at, "6 columns frame_a,frame_b,xa,ya,xb,yb",
                         std::to_string(f.size()) + " columns");
    }
    MatchRow r{parse_int64(f[0], at, "frame_a"),    parse_int64(f[1], at, "frame_b"),
               parse_finite_double(f[2], at, "xa"), parse_finite_double(f[3], at, "ya"),
               parse_finite_double(f[4], at, "xb"), parse_finite_double(f[5], at, "yb")};
    if (!rows.empty() && (rows.back().frame_a != r.frame_a || rows.back().frame_b != r.frame_b)) {
      closed.insert({rows.back().frame_a, rows.back().frame_b});
      if (closed.count({r.frame_a, r.frame_b}) != 0) {
        throw_format_error(
            at, "the lines of one frame pair together",
            "pair " + std::to_string(r.frame_a) + "," + std::to_string(r.frame_b) + " again");
      }
    }
    rows.push_back(r);
  });
  if (!magic) {
    throw SensorFormatError(name, 0, "the record 'dvs-matches,1'", "no records");
  }
  return rows;
}

std::vector<MatchRow> read_match_file(const std::string& path, const SensorLimits& limits) {
  std::string text;
  for_each_line(path, limits, [&](std::string_view line, std::size_t) {
    text.append(line);
    text.push_back('\n');
  });
  return parse_match_text(text, path);
}

std::string format_match_text(const std::vector<MatchRow>& rows) {
  std::string out = "dvs-matches,1\n";
  char buf[160];
  for (const MatchRow& r : rows) {
    std::snprintf(buf, sizeof buf, "%lld,%lld,%.3f,%.3f,%.3f,%.3f\n",
                  static_cast<long long>(r.frame_a), static_cast<long long>(r.frame_b), r.xa, r.ya,
                  r.xb, r.yb);
    out += buf;
  }
  return out;
}

void write_match_file(const std::string& path, const std::vector<MatchRow>& rows,
                      Overwrite policy) {
  write_file_safely(path, format_match_text(rows), policy);
}

SyncProblem make_sync_problem(const SensorLog& log, const std::vector<MatchRow>& rows,
                              std::int64_t row_shift) {
  if (!log.intrinsics) {
    throw std::invalid_argument("make_sync_problem: the log has no intrinsics");
  }
  SyncProblem p;
  p.gyro = log.gyro;
  p.frames = log.frames;
  p.intrinsics = *log.intrinsics;
  const auto index = [&](std::int64_t frame) -> std::int64_t { return frame + row_shift; };
  const auto inside = [&](std::int64_t i) {
    return i >= 0 && i < static_cast<std::int64_t>(log.frames.size());
  };
  for (const MatchRow& r : rows) {
    const std::int64_t a = index(r.frame_a);
    const std::int64_t b = index(r.frame_b);
    if (!inside(a) || !inside(b)) {
      continue;
    }
    if (p.pairs.empty() || p.pairs.back().frame_a != static_cast<std::size_t>(a) ||
        p.pairs.back().frame_b != static_cast<std::size_t>(b)) {
      p.pairs.push_back({static_cast<std::size_t>(a), static_cast<std::size_t>(b), {}});
    }
    p.pairs.back().points.push_back({{r.xa, r.ya}, {r.xb, r.yb}, {}, {}});
  }
  return p;
}

}  // namespace dvs::core
