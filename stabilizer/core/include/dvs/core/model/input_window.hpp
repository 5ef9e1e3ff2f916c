#pragma once

#include "dvs/core/model/stab_model.hpp"

// How far around a step's time T the model reads the real path, written once for every user:
// dvs_train's clip selection and evaluation, online::LearnedPredictor (and through its
// lookahead_ns() dvs_run's coverage check). A Gaussian base (ModelOptions::base) reads its own
// window from T and T − Δ, so it widens both sides.
namespace dvs::core::model {

struct InputWindow {
  TimeNs history_ns = 0;    // the oldest real pose read is at T − history_ns
  TimeNs lookahead_ns = 0;  // the newest at T + lookahead_ns
};

// The window of the pose history alone (no base): back to the anchor's and the virtual
// fallback's T − (max(past_real, past_virtual) + 1)Δ, ahead to T + future_real·Δ.
InputWindow input_window(const HistoryParams& history);

// The model's window: the history's, with the base's history added behind (it is read from each
// step, the oldest being T − (max(past_real, past_virtual) + 1)Δ at the latest) and the look-ahead
// the larger of future_real·Δ and the base's. `warmup_steps` zero-flow steps before the first
// frame (LearnedPredictor::set_warmup_steps) reach that many steps further back.
InputWindow input_window(const ModelOptions& options, int warmup_steps = 0);

// True when a track over [front, back] holds the whole window of a step at t.
inline bool window_covered(const InputWindow& w, TimeNs t, TimeNs front, TimeNs back) {
  return t - w.history_ns >= front && t + w.lookahead_ns <= back;
}

}  // namespace dvs::core::model
