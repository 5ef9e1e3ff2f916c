#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/motion/pose_lookup.hpp"
#include "dvs/core/motion/pose_queue.hpp"
#include "dvs/core/quaternion.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

// Rolling-shutter warp, docs/architecture.md §4.8. Image coordinates are pixels with (0, 0) at the
// top-left corner of the frame, x right and y down; row y is read at t0 + rs·y/H.
//
// For an input row y, H(y) = K_v · R(V) · R(q_r(t(y)))⁻¹ · K(o(t(y)))⁻¹ maps the input pixel to
// the output, with K(o) = [[fx, 0, cx + ox], [0, fy, cy + oy], [0, 0, 1]] and the virtual camera
// K_v = [[zoom·fx, 0, cx], [0, zoom·fy, cy], [0, 0, 1]] (o = 0; zoom > 1 crops in).

// Through a lens model (RollingShutterWarp(LensModel, ...)), the same map is taken ray by ray,
// since a distorting lens has no homography: input pixel -> ray through the input lens (its
// principal point moved by the OIS offset) -> R(V)·R(q_r(t(y)))⁻¹ -> output camera, which is the
// pinhole K_v above (LensOutput::kPinhole: the output is undistorted) or the same lens with its
// focal lengths times zoom (LensOutput::kSameLens: the output keeps the lens's look). A pinhole
// LensModel with a pinhole output takes the homography path, bit for bit.
enum class LensOutput : std::uint8_t { kPinhole, kSameLens };
const char* to_string(LensOutput output);  // "pinhole", "same"

// The real orientation and the OIS offset (pixels) at one row time.
struct RowPose {
  Quat q;
  double ox = 0.0;
  double oy = 0.0;
};

struct WarpMeshParams {
  int rows =
      12;  // mesh vertices down; vertex row i sits at y = H·i/(rows − 1), t_i = t0 + rs·i/(rows−1)
  int cols = 12;  // mesh vertices across; vertex column j sits at x = W·j/(cols − 1)
  double zoom = 1.0;
  // Output→input: after the mid-row inverse, re-evaluate at the found row (secant steps on the
  // row) until that row's own inverse lands within the tolerance of it, at most this many times.
  int max_inverse_iterations = 6;
  double inverse_tolerance_px = 1e-3;
  void validate() const;  // throws std::invalid_argument: rows, cols >= 2, zoom > 0, ...
};

struct MeshPoint {
  double x = 0.0;
  double y = 0.0;
};

struct InverseResult {
  MeshPoint p;         // input pixel
  int iterations = 0;  // row re-evaluations after the mid-row inverse
  bool converged = false;
};

class RollingShutterWarp {
 public:
  // Intrinsics already scaled to the frame (width, height > 0, fx, fy > 0).
  explicit RollingShutterWarp(const Intrinsics& intrinsics, const WarpMeshParams& params = {});
  // Through a lens model (its intrinsics are the frame's); see LensOutput.
  RollingShutterWarp(const LensModel& lens, const WarpMeshParams& params,
                     LensOutput output = LensOutput::kPinhole);

  // Poses sampled evenly over the readout: sample s belongs to row y = H·s/(N − 1); N = 1 means a
  // global shutter. Between samples the pose is nlerp-ed and the OIS offset lerp-ed; rows outside
  // [0, H] use the end samples. With N = rows the mesh vertex rows use the samples exactly.
  // The storage is reused across frames (no allocation once N stops growing).
  void set_frame(std::span<const RowPose> row_poses, const Quat& virtual_pose);

  // H(y) as defined above (input row y → output); the pinhole part only (no lens distortion).
  Eigen::Matrix3d row_homography(double y) const;
  Eigen::Matrix3d row_inverse_homography(double y) const;

  MeshPoint forward(const MeshPoint& input) const;  // at the input's own row
  InverseResult inverse(const MeshPoint& output) const;

  // rows·cols vertices, row-major: out[i·cols + j] is the image of input vertex (i, j).
  void forward_mesh(std::span<MeshPoint> out) const;
  // rows·cols vertices, row-major: out[i·cols + j] is the input pixel that output vertex (i, j)
  // comes from. Returns how many vertices did not converge (their last estimate is kept).
  int inverse_mesh(std::span<MeshPoint> out) const;

  MeshPoint vertex(int i, int j) const;  // grid position of vertex (i, j), input or output
  const WarpMeshParams& params() const { return params_; }
  const Intrinsics& intrinsics() const { return k_; }
  // True when the map goes ray by ray through a lens model (not a pinhole-to-pinhole homography).
  bool uses_lens() const { return lens_path_; }
  const LensModel& lens() const { return lens_; }
  std::size_t vertex_count() const {
    return static_cast<std::size_t>(params_.rows) * static_cast<std::size_t>(params_.cols);
  }

 private:
  RowPose pose_at_row(double y) const;
  // The secant row search; at_row(y) is row y's own inverse map of the output point.
  template <typename RowInverse>
  InverseResult solve_row(RowInverse&& at_row) const;
  MeshPoint lens_forward(const MeshPoint& input, bool* ok) const;
  // Output ray (camera frame of the virtual camera) of an output pixel.
  Eigen::Vector3d output_ray(const MeshPoint& output, bool* ok) const;
  MeshPoint lens_inverse_at_row(double y, const Eigen::Vector3d& output_ray, bool* ok) const;

  Intrinsics k_;
  WarpMeshParams params_;
  std::vector<RowPose> samples_;
  Quat virtual_;
  Eigen::Matrix3d kv_;
  Eigen::Matrix3d kv_inv_;
  bool lens_path_ = false;
  LensModel lens_;      // input lens (pinhole of k_ when built from intrinsics)
  LensModel out_lens_;  // output camera (zoomed)
};

// Fills `out` (N >= 1 entries) with the real pose and OIS offset at t0 + rs·s/(N − 1) (t0 when
// N = 1). `ois` may be empty (no OIS: zero offsets, not counted as missing). Returns how many of
// the 2N lookups were not
// inside their data (clamped or empty); the values are still the clamped ones.
int sample_row_poses(const PoseSource& real, std::span<const OisSample> ois,
                     const FrameTiming& frame, std::span<RowPose> out);
int sample_row_poses(const PoseSource& real, const OisQueue& ois, const FrameTiming& frame,
                     std::span<RowPose> out);

}  // namespace dvs::core
