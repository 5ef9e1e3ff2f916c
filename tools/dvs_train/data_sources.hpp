#pragma once

#include <string>
#include <vector>

#include "dvs/core/training/sequence.hpp"

// Loading training recordings into TrainSequence for dvs_train.
namespace dvs::train_tool {

struct FlowSettings {
  int w = 0, h = 0;       // the network's flow input size; 0: do not load flows
  std::string cache_dir;  // binary caches of the shrunk flows; empty: no cache
};

// A folder in the paper's dataset layout (dvs_synth writes it too). Flows come from its flo/
// and flo_back/ folders (pair k uses the k-th file of each, k >= 1 ↔ frames k−1, k).
core::training::TrainSequence load_paper_folder(const std::string& folder,
                                                const FlowSettings& flow);

// The real phone capture (gyro.txt + framestamp.txt) with the time sync of
// tests/data/phone/SYNC.md (axis map YXZ, gyro = frame start − 3.14 ms). Sensor-only.
core::training::TrainSequence load_phone_capture(const std::string& folder);

// A Gyroflow .gcsv with frames at a fixed rate (its video is not decoded here). Sensor-only.
core::training::TrainSequence load_gcsv(const std::string& path, double fps,
                                        const core::Intrinsics& camera);

}  // namespace dvs::train_tool
