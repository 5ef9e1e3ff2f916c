#pragma once

#include <string>
#include <vector>

#include "dvs/core/recording/recording.hpp"
#include "dvs/core/training/sequence.hpp"

// One recording (any format core::open_recording reads) as training data, trimmed by one rule
// for every format.
namespace dvs::core::training {

struct SequenceOptions {
  std::string name;  // the sequence's name in messages and logs
  // Sensor-only training on a frame log that lists more frames than the images kept (a phone
  // capture): every logged frame (Recording::frame_table) instead of the frames to stabilize.
  bool every_logged_frame = false;
  // A gyro gap longer than this splits the log: training uses the longest stretch without one,
  // so that no clip integrates across a hole (a phone capture has one of 235 ms near its end).
  TimeNs max_gyro_gap_ns = 100'000'000;
};

// The real orientation from the longest gap-free stretch of the gyro, the centre times of the
// contiguous run of frames inside it, the first frame's readout and the intrinsics as the loss
// camera. `flows` (one per frame of rec.log.frames, flows[k] the pair (k−1, k), or empty) is cut
// to the same frames, the first frame's pair emptied. Throws std::runtime_error naming the
// recording when it has no gyro samples.
TrainSequence training_sequence(const Recording& rec, const SequenceOptions& options,
                                std::vector<std::vector<float>> flows = {});

}  // namespace dvs::core::training
