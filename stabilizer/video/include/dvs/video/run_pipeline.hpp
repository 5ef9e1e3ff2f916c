#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/video/optical_flow.hpp"
#include "dvs/video/video_io.hpp"

// dvs_run's pipeline: decode -> (flow fwd+bwd, OIS removed -> network input) -> online
// stabilizer (model / baseline -> virtual pose -> rolling-shutter inverse mesh) -> remap with the
// crop -> encode. Decoding and encoding run on their own threads behind bounded queues; the
// stabilizer holds only the frames waiting for their look-ahead.
namespace dvs::video {

struct RunOptions {
  double zoom = 1.15;  // crop of the virtual camera (K_v = zoom·f); 1 = no crop
  int mesh_rows = 12;
  int mesh_cols = 12;
  core::online::RotationPipeline pipeline = core::online::RotationPipeline::kFloat;
  // Keep the virtual camera where the crop stays inside the frame (angle from the zoom).
  bool limit_to_crop = true;
  Codec codec = Codec::kMp4v;
  FlowPreset flow_preset = FlowPreset::kUltrafast;
  // DIS runs at this width (height from the aspect ratio, rounded to a multiple of the model's
  // input); the model's input is box-averaged from it.
  int flow_width = 480;
  // Frames of the log/video to stabilize: [first_frame, first_frame + frame_count); -1 = to the
  // end. Video frames before first_frame are decoded and skipped.
  long first_frame = 0;
  long frame_count = -1;
  bool threaded = true;                // decode and encode threads
  std::filesystem::path path_csv;      // camera path: t_ns, real and virtual quaternions
  std::filesystem::path side_by_side;  // input | output at half size each
  std::filesystem::path plot_png;      // real vs virtual rotation per axis
  // Called about twice a second from the compute thread (frames done, frames expected).
  std::function<void(long, long, double)> progress;
};

// Accumulated wall time per stage, in seconds (each stage on its own thread where threaded).
struct StageTimes {
  double decode = 0, flow = 0, model = 0, mesh = 0, render = 0, encode = 0;
};

struct RunResult {
  long frames = 0;
  double seconds = 0.0;
  StageTimes stages;
  long mesh_unconverged = 0;
  long frames_without_full_lookahead = 0;
  long missing_lookups = 0;
  core::smoothing::PosePath real_path;     // at each frame centre
  core::smoothing::PosePath virtual_path;  // V_k
  std::string predictor;
  std::string fourcc;
};

// Stabilizes `input` with the sensor `log` (frames[k] is video frame k; intrinsics present, any
// size: they are scaled to the video). Writes `output` under a temporary name, renamed at the end.
// Throws VideoError / std::invalid_argument with messages naming what is wrong.
RunResult run_stabilizer(const std::filesystem::path& input, const core::SensorLog& log,
                         const std::filesystem::path& output,
                         std::unique_ptr<core::online::VirtualPosePredictor> predictor,
                         const RunOptions& options = {});

// The intrinsics of `k` scaled to a w x h frame.
core::Intrinsics scale_intrinsics(const core::Intrinsics& k, int w, int h);

}  // namespace dvs::video
