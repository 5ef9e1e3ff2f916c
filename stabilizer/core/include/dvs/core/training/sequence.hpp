#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dvs/core/losses/losses.hpp"
#include "dvs/core/model/input_window.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/motion/pose_history.hpp"

// Training data in memory: one recording's real orientation, its frame times and (optionally)
// the network's flow input for every consecutive frame pair.
namespace dvs::core::training {

struct TrainSequence {
  std::string name;
  OrientationTrack real;
  // The orientation a corrupted gyro measures (training::corrupted_track); empty: the gyro is
  // exact. When set, the network sees it and the losses judge what the viewer sees of `real`
  // (trainer.cpp, "Gyro corruption").
  OrientationTrack measured;
  std::vector<TimeNs> frame_times;  // frame centre times, increasing
  // Rolling-shutter readout of every frame (FrameTiming::readout_ns): the residual flow input
  // (model::rotation_flow) reads each row at its own time.
  TimeNs readout_ns = 0;
  losses::LossCamera camera;
  // flows[k] (k >= 1): the [4][flow_h][flow_w] network input between frames k−1 and k (see
  // model::flow_input); flows[0] and missing pairs are empty. Empty when there is no flow.
  std::vector<std::vector<float>> flows;
  int flow_w = 0, flow_h = 0;

  bool has_flow(std::size_t k) const { return k < flows.size() && !flows[k].empty(); }
  std::size_t flow_pairs() const {
    std::size_t n = 0;
    for (std::size_t k = 0; k < flows.size(); ++k) {
      n += has_flow(k) ? 1 : 0;
    }
    return n;
  }
};

// A training clip: `length` consecutive frames of one sequence from `start`.
struct ClipRef {
  int sequence = 0;
  int start = 0;
};

// Every start frame (every `stride` frames) whose clip of `length` frames has real poses over the
// model's whole input window (model::input_window: no clamped lookups, so no window dvs_run would
// refuse) from the frame before the clip to its last frame and, when `need_flow`, a flow for each
// frame.
std::vector<ClipRef> clip_starts(const std::vector<TrainSequence>& data, int length,
                                 const model::InputWindow& window, bool need_flow, int stride = 1);
// The same for a model without a Gaussian base.
inline std::vector<ClipRef> clip_starts(const std::vector<TrainSequence>& data, int length,
                                        const HistoryParams& history, bool need_flow,
                                        int stride = 1) {
  return clip_starts(data, length, model::input_window(history), need_flow, stride);
}

// Frame times at a fixed rate across a gyro log (for sensor-only training on a gyro log that
// comes without frames): the first frame `margin_ns` after the first sample.
std::vector<TimeNs> uniform_frame_times(TimeNs first, TimeNs last, double fps, TimeNs margin_ns);

}  // namespace dvs::core::training
