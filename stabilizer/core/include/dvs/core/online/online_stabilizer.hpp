#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <vector>

#include "dvs/core/fixed/fixed_gyro_integration.hpp"
#include "dvs/core/fixed/fixed_mesh.hpp"
#include "dvs/core/horizon/horizon_lock.hpp"
#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/mesh/warp_mesh.hpp"
#include "dvs/core/motion/pose_queue.hpp"
#include "dvs/core/motion/timed_ring.hpp"
#include "dvs/core/online/virtual_pose_predictor.hpp"
#include "dvs/core/smoothing/crop_limit.hpp"

namespace dvs::core::online {

// Which rotation pipeline integrates the gyro, looks poses up and builds the warp mesh.
enum class RotationPipeline : std::uint8_t {
  kFloat,  // double precision (gyro_integration, warp_mesh)
  kFixed,  // integer only: Q2.30 integration and lookups, Q20.12 mesh (fixed_mesh)
};

struct OnlineOptions {
  Intrinsics intrinsics;  // of the frames the mesh is for (the rendered size)
  WarpMeshParams mesh;    // vertices and the crop (zoom) of the virtual camera
  RotationPipeline pipeline = RotationPipeline::kFloat;
  // The input lens (its intrinsics must equal `intrinsics`); unset = the pinhole of
  // `intrinsics`. A distorting lens makes the mesh go ray by ray (warp_mesh.hpp); the fixed
  // pipeline runs the same map in integers through its Q.30 twin (fixed_lens.hpp).
  std::optional<LensModel> lens;
  LensOutput lens_output = LensOutput::kPinhole;
  // Horizon lock, a post-step on the predictor's virtual pose before the crop limit (fed by
  // push_accel; without accelerometer samples it does nothing).
  std::optional<horizon::HorizonLockOptions> horizon;
  // Keep the virtual camera within this angle of the real one at the frame centre, so that the
  // crop stays inside the frame. < 0: the crop limit of the zoom (crop_limit(options): exact and
  // axis-aware for a pinhole, an angle through the lens when one is set); 0: no limit.
  double max_deviation_rad = -1.0;
  // Bounded queues (sizes are fixed here; nothing grows with the video's length).
  std::size_t gyro_capacity = 8192;  // samples: ~8 s at 1 kHz, far above the ~1 s window needed
  std::size_t ois_capacity = 8192;
  std::size_t max_pending_frames = 64;  // frames waiting for their look-ahead (push throws)
};

// What the stabilizer hands back for one frame.
struct FrameOutput {
  std::int64_t index = 0;  // 0-based, in push_frame order
  FrameTiming timing;
  Quat real_pose;     // q_r at the frame centre
  Quat virtual_pose;  // V_k (after the crop limit)
  // Inverse warp mesh, row-major mesh.rows x mesh.cols: the input pixel each output vertex samples
  // (vertex (i, j) at x = W j/(cols-1), y = H i/(rows-1), frame-edge convention).
  std::vector<MeshPoint> inverse_mesh;
  int mesh_unconverged = 0;
  int missing_lookups = 0;  // row-pose / OIS lookups outside the data (clamped)
  // False for frames released by end_sensors() / finish() before their look-ahead was covered:
  // their look-ahead shrank to the data (OnlineStabilizer's class comment).
  bool look_ahead_complete = true;
  // Horizon lock (when enabled): the fraction of the roll correction applied (0..1) and the
  // output's roll against the estimated gravity after it; nullopt without gravity yet.
  std::optional<double> horizon_strength;
  std::optional<double> horizon_roll_rad;
};

// Thrown by push_frame / push_gyro / push_ois when the caller has stopped taking frames out:
// a frame that pop() would return is waiting, and the push would exceed a bound (the
// max_pending_frames frames, or a full sensor queue whose oldest sample that frame still needs).
// The refused push changed nothing: pop() until it returns nothing, then push again.
class FramesNotTakenError : public std::length_error {
 public:
  using std::length_error::length_error;
};

// Live stabilization: feed gyro samples, OIS samples and frame timings as they arrive (each
// stream in increasing time; the streams may interleave in any order), plus each frame's flow
// input (the pair previous -> this frame) when the predictor uses flow. A frame comes out of
// pop() once the gyro reaches its centre time + the predictor's look-ahead (and, when OIS samples
// are fed, the OIS reaches the end of its readout). Frames come out in order. Memory is bounded:
// fixed-capacity pose queues, evicted as the frames move on, and at most max_pending_frames.
//
// The contract (docs/embedding.md): after every push, call pop() until it returns nothing. The
// queues are evicted only as frames are popped, so a caller that stops popping gets
// FramesNotTakenError from the next push that would overflow, never silently lost data.
//
// At either end of the sensor data (docs/architecture.md §4.9) the look-ahead and the history
// shrink to what the data has, smoothly, as they must at the end of a live stream: the predictor
// reads the real poses through a source whose span() is [first gyro sample, last one once the
// sensors have ended]. The Gaussian smoothers (GaussianPredictor, a learned model's base) keep
// only the window's samples inside that span (smoothing::gaussian_smoothed); the readers of single
// poses (the learned model's inputs, the EIS filter, horizon lock's look at the future) hold the
// nearest end's pose (the lookups' clamp), as a stream's newest pose is all there is.
class OnlineStabilizer {
 public:
  OnlineStabilizer(const OnlineOptions& options, std::unique_ptr<VirtualPosePredictor> predictor);
  ~OnlineStabilizer();
  OnlineStabilizer(const OnlineStabilizer&) = delete;
  OnlineStabilizer& operator=(const OnlineStabilizer&) = delete;

  // Throw std::invalid_argument on time going backwards or non-finite values, and
  // FramesNotTakenError when the queue is full and a ready frame still needs its oldest sample.
  void push_gyro(const GyroSample& sample);
  void push_ois(const OisSample& sample);
  // Accelerometer samples (camera frame, any unit; gravity_estimator.hpp), in increasing time.
  // Used by the horizon lock only; ignored without it.
  void push_accel(const horizon::AccelSample& sample);
  // `flow`: the predictor's flow input ([4][flow_height][flow_width]) between the previous frame
  // and this one; empty for the first frame or when the predictor uses no flow (zeros are used).
  // Throws std::length_error when max_pending_frames frames already wait for gyro (feed more
  // gyro), FramesNotTakenError when one of them is ready (pop() first).
  void push_frame(const FrameTiming& timing, std::span<const float> flow = {});
  // The end of the sensor streams while frames may still come (a log that ends with the video):
  // every pending frame, and every frame pushed from now on, is ready with the look-ahead the
  // data has (FrameOutput::look_ahead_complete). Sensor pushes after it throw std::logic_error.
  void end_sensors();
  // The end of all streams: end_sensors(), and no more frames.
  void finish();

  // The next ready frame, if any.
  std::optional<FrameOutput> pop();
  std::size_t pending_frames() const { return pending_.size(); }
  // The newest gyro time fed (nullopt before the first sample).
  std::optional<TimeNs> gyro_until() const;
  const VirtualPosePredictor& predictor() const { return *predictor_; }
  const OnlineOptions& options() const { return options_; }
  // The real orientation source the predictor reads (double view of either pipeline).
  const PoseSource& real_poses() const;

 private:
  struct PendingFrame {
    std::int64_t index = 0;
    FrameTiming timing;
    std::vector<float> flow;
  };
  class FixedRealPoses;

  bool ready(const PendingFrame& f) const;
  // The real poses' span for the predictor: from the first gyro sample, to the last once the
  // sensors have ended (unbounded before: more data is coming).
  DataSpan real_span() const;
  // Throws FramesNotTakenError when the front frame is ready and dropping a full queue's oldest
  // sample (second oldest at `second_oldest_ns`) would take data it needs.
  void check_taken(const char* stream, std::size_t size, std::size_t capacity,
                   TimeNs second_oldest_ns) const;
  FrameOutput process(PendingFrame& f);
  void mesh_float(const FrameTiming& t, const Quat& v, FrameOutput& out);
  void mesh_fixed(const FrameTiming& t, const Quat& v, FrameOutput& out);
  void evict(TimeNs keep_from);
  void feed_gravity();

  OnlineOptions options_;
  std::unique_ptr<VirtualPosePredictor> predictor_;
  // Float pipeline.
  GyroPoseQueue gyro_;
  OisQueue ois_;
  RollingShutterWarp warp_;
  std::vector<RowPose> row_poses_;
  // Fixed pipeline.
  std::unique_ptr<FixedRealPoses> fixed_;
  TimedRing<fx::OisSampleQ> ois_fixed_;
  std::vector<fx::FixedRowPose> fixed_rows_;
  std::vector<fx::PointQ12> fixed_points_;
  fx::FixedLensSetup fixed_lens_;  // pinhole unless OnlineOptions::lens

  std::optional<TimeNs> gyro_from_;
  std::optional<TimeNs> gyro_until_;
  std::optional<TimeNs> ois_until_;
  std::deque<PendingFrame> pending_;
  std::int64_t next_index_ = 0;
  bool sensors_ended_ = false;
  bool finished_ = false;
  smoothing::CropLimit crop_limit_;
  std::vector<float> zero_flow_;
  // Horizon lock.
  std::unique_ptr<horizon::GravityEstimator> gravity_;
  std::unique_ptr<horizon::HorizonLock> horizon_;
  std::deque<horizon::AccelSample> accel_;
  std::optional<TimeNs> accel_until_;
};

// The least room the crop (K_v = zoom·f) of a pinhole leaves between the virtual and the real
// camera: the largest turn that keeps the whole crop window inside the frame about the worst axis
// (smoothing::pinhole_crop_margin; the frame's centre pose, the rolling shutter's spread of row
// poses not counted). The stabilizer itself limits each turn along its own axis
// (crop_limit(options)). The old single angle, atan(half the smaller margin / f), measured at the
// centre and ignored the corners that a little roll with the pitch swings out: it allowed 26 %
// more at a phone's field of view (2.67 against 2.12 degrees, W/f 1.27, 16:9, zoom 1.15) and
// 71 % more at 93 degrees (4.48 against 2.62), so the crop left the frame at the limit.
double crop_margin_angle(const Intrinsics& k, double zoom);

// The same through a lens: for each edge's midpoint (through the principal point's row and
// column), the angle from the optical axis of the input lens's ray there minus that of the
// output camera's ray at the same pixel; the smallest of the four, or 0 when the output's edge
// lies beyond the input's. A fisheye with an undistorted output sees far more than its pinhole
// formula says; the same fisheye zoomed sees less.
double crop_margin_angle(const LensModel& input, const LensModel& output);

// The margin the stabilizer uses for these options: the lens formula for a distorting lens, the
// pinhole one otherwise (the least room over all axes).
double crop_margin_angle(const OnlineOptions& options);

// The crop limit the stabilizer applies for these options: max_deviation_rad's cone when it is
// given (>= 0), the lens's margin as a cone for a distorting lens, else the pinhole window itself
// (each axis its own room).
smoothing::CropLimit crop_limit(const OnlineOptions& options);

}  // namespace dvs::core::online
