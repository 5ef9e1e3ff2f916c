#include "dvs/core/model/input_window.hpp"

#include <algorithm>

namespace dvs::core::model {

InputWindow input_window(const HistoryParams& history) {
  return {
      static_cast<TimeNs>(std::max(history.past_real, history.past_virtual) + 1) * history.step_ns,
      static_cast<TimeNs>(history.future_real) * history.step_ns};
}

InputWindow input_window(const ModelOptions& options, int warmup_steps) {
  InputWindow w = input_window(options.history);
  w.history_ns +=
      static_cast<TimeNs>(warmup_steps) * options.history.step_ns + base_history_ns(options);
  w.lookahead_ns = std::max(w.lookahead_ns, base_lookahead_ns(options));
  return w;
}

}  // namespace dvs::core::model
