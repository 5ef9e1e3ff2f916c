#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dvs/core/horizon/horizon_lock.hpp"
#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/video/optical_flow.hpp"
#include "dvs/video/video_io.hpp"

// dvs_run's pipeline: decode (libavcodec, 4:2:0 planes as stored, stream timestamps) -> (flow
// fwd+bwd on the luma plane, OIS removed -> network input) -> online stabilizer (model / baseline
// -> virtual pose -> rolling-shutter inverse mesh) -> remap of the Y, U and V planes with the crop
// -> encode (libx264 by default) with the input's timestamps, audio and other streams copied.
// Decoding and encoding run on their own threads behind bounded queues; the stabilizer holds only
// the frames waiting for their look-ahead.
namespace dvs::video {

struct RunOptions {
  double zoom = 1.15;  // crop of the virtual camera (K_v = zoom·f); 1 = no crop
  int mesh_rows = 12;
  int mesh_cols = 12;
  core::online::RotationPipeline pipeline = core::online::RotationPipeline::kFloat;
  // Keep the virtual camera where the crop stays inside the frame (angle from the zoom).
  bool limit_to_crop = true;
  // The camera's lens (any size of the same aspect: scaled to the video); it replaces the log's
  // pinhole intrinsics. Unset = the log's pinhole. lens_output: the output camera (warp_mesh.hpp).
  std::optional<core::LensModel> lens;
  core::LensOutput lens_output = core::LensOutput::kPinhole;
  // Horizon lock (a post-step on the virtual pose; horizon_lock.hpp), fed by `accel`
  // (camera-frame specific force, the log's clock, increasing times; any unit).
  std::optional<core::horizon::HorizonLockOptions> horizon;
  std::vector<core::horizon::AccelSample> accel;
  // Encoder, quality and the overwrite policy of every output (the main video and the side
  // outputs). The default is libx264 at CRF 20, preset veryfast, replacing existing files
  // (dvs_run refuses them unless -y).
  EncodeOptions encode;
  // 10-bit (or deeper) input: process and encode at 10 bits (yuv420p10le) unless encode.pix_fmt
  // says otherwise. false: everything at 8 bits.
  bool keep_depth = true;
  // Copy the input's audio / subtitle / data streams, metadata and rotation tag into the output.
  bool copy_streams = true;
  FlowPreset flow_preset = FlowPreset::kUltrafast;
  // DIS runs at this width (height from the aspect ratio, rounded to a multiple of the model's
  // input); the model's input is box-averaged from it.
  int flow_width = 480;
  // Frames of the log/video to stabilize: [first_frame, first_frame + frame_count); -1 = to the
  // end. Video frames before first_frame are decoded and skipped.
  long first_frame = 0;
  long frame_count = -1;
  bool threaded = true;  // decode and encode threads
  // A file has every sensor sample at hand, so each frame's samples are pushed a look-ahead
  // before the frame instead of as they would arrive live. The stabilizer reads nothing past a
  // frame's look-ahead, so the output is the same either way (RunPipeline test); the frames just
  // leave as soon as their flow is done instead of waiting a look-ahead in memory (at 1080p30 and
  // 0.4 s that is 12 frames, 37 MB, fewer in flight, and the warp reads sources still warm).
  // false = the live order, as a device would see it. Horizon lock always runs in the live
  // order: its gravity estimate takes in every accelerometer sample that has arrived when a
  // frame leaves, so an early feed would change it.
  bool feed_sensors_early = true;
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
  // The most decoded frames that waited for their mesh at once (the look-ahead's frames when
  // the sensors are fed live; RunOptions::feed_sensors_early).
  long max_frames_waiting = 0;
  long missing_lookups = 0;
  // Horizon lock: frames it ran on (gravity known), and the lowest strength it used.
  long horizon_frames = 0;
  double horizon_min_strength = 1.0;
  core::smoothing::PosePath real_path;     // at each frame centre
  core::smoothing::PosePath virtual_path;  // V_k
  std::string predictor;
  std::string fourcc;   // the encoder, e.g. "libx264"
  std::string pix_fmt;  // the encoder's pixel format, e.g. "yuv420p10le"
  int copied_streams = 0;
  std::vector<std::string> notes;  // streams that could not be copied, and why
};

// Stabilizes `input` (a video file, or an image sequence with its nominal rate) with the sensor
// `log` (frames[k] is video frame k; intrinsics present, any size: they are scaled to the video).
// Before the first frame is decoded it refuses (core::OutputRefused) an output or side output
// that is the same file as an input or as another output, or that exists when encode.overwrite is
// not kYes, and checks that every output can be created. Every output is written under a unique
// temporary name and renamed only when complete; on any error none of them is touched.
// Throws VideoError / std::invalid_argument with messages naming what is wrong.
RunResult run_stabilizer(const VideoSource& input, const core::SensorLog& log,
                         const std::filesystem::path& output,
                         std::unique_ptr<core::online::VirtualPosePredictor> predictor,
                         const RunOptions& options = {});

// The intrinsics of `k` scaled to a w x h frame.
core::Intrinsics scale_intrinsics(const core::Intrinsics& k, int w, int h);

}  // namespace dvs::video
