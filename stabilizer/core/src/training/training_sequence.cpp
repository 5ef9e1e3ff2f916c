#include "dvs/core/training/training_sequence.hpp"

#include <stdexcept>

namespace dvs::core::training {

TrainSequence training_sequence(const Recording& rec, const SequenceOptions& options,
                                std::vector<std::vector<float>> flows) {
  const std::vector<GyroSample>& all = rec.log.gyro;
  if (all.empty()) {
    throw std::runtime_error(options.name + ": no gyro samples");
  }
  std::size_t best_begin = 0, best_end = 0, begin = 0;
  for (std::size_t i = 1; i <= all.size(); ++i) {
    if (i == all.size() || all[i].t_ns - all[i - 1].t_ns > options.max_gyro_gap_ns) {
      if (i - begin > best_end - best_begin) {
        best_begin = begin;
        best_end = i;
      }
      begin = i;
    }
  }
  TrainSequence seq;
  seq.name = options.name;
  seq.real = OrientationTrack::from_gyro(std::vector<GyroSample>(
      all.begin() + static_cast<long>(best_begin), all.begin() + static_cast<long>(best_end)));
  const std::vector<FrameTiming>& frames =
      options.every_logged_frame && !rec.frame_table.empty() ? rec.frame_table : rec.log.frames;
  std::size_t first = 0, last = frames.size();
  while (first < last && frames[first].centre_ns() < seq.real.front_time())
    ++first;
  while (last > first && frames[last - 1].centre_ns() > seq.real.back_time())
    --last;
  for (std::size_t k = first; k < last; ++k) {
    seq.frame_times.push_back(frames[k].centre_ns());
  }
  seq.readout_ns = frames.empty() ? 0 : frames.front().readout_ns;
  seq.camera = losses::LossCamera::from(*rec.log.intrinsics);
  if (!flows.empty() && first < last) {
    seq.flows.assign(std::make_move_iterator(flows.begin() + static_cast<long>(first)),
                     std::make_move_iterator(flows.begin() + static_cast<long>(last)));
    seq.flows.front().clear();  // its pair reaches a frame before the sequence
  }
  return seq;
}

}  // namespace dvs::core::training
