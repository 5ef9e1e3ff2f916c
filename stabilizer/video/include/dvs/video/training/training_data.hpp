#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dvs/core/recording/recording.hpp"
#include "dvs/core/training/flow_cache.hpp"
#include "dvs/core/training/sequence.hpp"

// Loading training recordings into TrainSequence for dvs_train.
namespace dvs::video::training {

// Flow loads so far: how many came from a cache and how long flows took in all.
struct FlowLoadStats {
  int cache_hits = 0, cache_misses = 0;
  double seconds = 0.0;
};

struct FlowSettings {
  int w = 0, h = 0;       // the network's flow input size; 0: do not load flows
  std::string cache_dir;  // binary caches of the shrunk flows; empty: no cache
  // Decode videos (a paper folder's .mp4 without flo/, a .gcsv's video) and compute their flows
  // as dvs_run does (DIS at about dis_width wide with `preset`, OIS removed, flow_input).
  bool from_video = true;
  int dis_width = 480;
  std::string preset = "ultrafast";
  bool verbose = true;             // cache hit/miss, timing and progress lines on stdout
  FlowLoadStats* stats = nullptr;  // accumulated when set
  // Part of every cache key (core::training::kFlowInputVersion); another value only in tests.
  int flow_input_version = core::training::kFlowInputVersion;
};

// How a recording is read (calibration file, focal length): core::open_recording's hints.
struct RecordingSettings {
  core::RecordingHints hints;
};

// A folder in the paper's dataset layout (dvs_synth writes it too). Flows come from its flo/
// and flo_back/ folders (pair k uses the k-th file of each, k >= 1 ↔ frames k−1, k), or, when it
// has none, from its video (the folder's .mp4), whose frame count must match the frame log.
core::training::TrainSequence load_paper_folder(const std::string& folder, const FlowSettings& flow,
                                                const RecordingSettings& settings = {});

// A phone capture (gyro.txt + framestamp.txt), read through core::open_recording: its axes, time
// offset and readout come from its calibration file (settings.hints.calibration, or dvs.calib.txt
// in the folder). Every logged frame, sensor-only, on the longest stretch without a gyro gap.
core::training::TrainSequence load_phone_capture(const std::string& folder,
                                                 const RecordingSettings& settings = {});

// A Gyroflow .gcsv with frames at a fixed rate over the gyro's span and no video. Sensor-only.
core::training::TrainSequence load_gcsv(const std::string& path, double fps,
                                        const core::Intrinsics& camera,
                                        const RecordingSettings& settings = {});

// The video beside a .gcsv: STEM.mp4, .mov, .mkv or .avi (either case); empty when none.
std::string video_beside_gcsv(const std::string& gcsv);

// A .gcsv with its video, read as dvs_run reads them (video::open_video_recording): time 0 is
// the first frame, frames at the video's own timestamps (readout from the file's
// frame_readout_time), intrinsics from the hints, a calibration or width / 1.27. Frames outside
// the gyro are dropped; flows (when flow.w > 0 and flow.from_video) are decoded from the video.
core::training::TrainSequence load_gcsv_video(const std::string& gcsv, const std::string& video,
                                              const FlowSettings& flow,
                                              const RecordingSettings& settings = {});

// Every recording of a training run, and its synthetic sequences.
struct TrainingInputs {
  std::vector<std::string> paper, phone, gcsv;
  std::vector<std::string> gcsv_video;  // one per gcsv; empty: the video beside it, if any
  std::map<std::string, std::string> calibration;  // data path -> its calibration file
  std::optional<double> focal_px;                  // for logs that have none
  double gcsv_fps = 30.0;                          // frames of a .gcsv without a video
  core::Intrinsics gcsv_camera{1511.8, 1511.8, 960.0, 540.0, 1920, 1080};  // and its camera
  int synthetic = 0;  // built-in sequences, 12 s each, seeded seed·1000 + i + 1
  std::uint64_t synthetic_seed = 1;
  bool synthetic_flows = false;  // with exact rotation flows of the flow settings' size
};

// The paper folders, phone captures, .gcsv recordings (each read by its loader above) and the
// synthetic sequences, in that order.
std::vector<core::training::TrainSequence> load_training_data(const TrainingInputs& inputs,
                                                              const FlowSettings& flow);

}  // namespace dvs::video::training
