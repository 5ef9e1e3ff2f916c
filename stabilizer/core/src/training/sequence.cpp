#include "dvs/core/training/sequence.hpp"

#include <cmath>
#include <stdexcept>

namespace dvs::core::training {

std::vector<ClipRef> clip_starts(const std::vector<TrainSequence>& data, int length,
                                 const model::InputWindow& window, bool need_flow, int stride) {
  if (length < 1 || stride < 1) {
    throw std::invalid_argument("clip_starts: clip length and stride must be >= 1");
  }
  std::vector<ClipRef> out;
  const TimeNs back = window.history_ns;
  const TimeNs ahead = window.lookahead_ns;
  for (std::size_t s = 0; s < data.size(); ++s) {
    const TrainSequence& seq = data[s];
    if (seq.real.empty()) {
      continue;
    }
    const int frames = static_cast<int>(seq.frame_times.size());
    for (int k = 1; k + length <= frames; k += stride) {
      if (seq.frame_times[static_cast<std::size_t>(k) - 1] - back < seq.real.front_time() ||
          seq.frame_times[static_cast<std::size_t>(k + length) - 1] + ahead >
              seq.real.back_time()) {
        continue;
      }
      bool ok = true;
      for (int j = k; need_flow && ok && j < k + length; ++j) {
        ok = seq.has_flow(static_cast<std::size_t>(j));
      }
      if (ok) {
        out.push_back({static_cast<int>(s), k});
      }
    }
  }
  return out;
}

std::vector<TimeNs> uniform_frame_times(TimeNs first, TimeNs last, double fps, TimeNs margin_ns) {
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    throw std::invalid_argument("uniform_frame_times: fps must be positive");
  }
  std::vector<TimeNs> out;
  const double period = 1e9 / fps;
  for (long i = 0;; ++i) {
    const TimeNs t = first + margin_ns + static_cast<TimeNs>(std::llround(period * i));
    if (t > last - margin_ns) {
      break;
    }
    out.push_back(t);
  }
  return out;
}

}  // namespace dvs::core::training
