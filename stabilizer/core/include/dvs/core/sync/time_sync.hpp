#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

// One tracked point: its pixel in frame `frame_a` and in frame `frame_b` (x right, y down).
struct PointMatch {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  // The sensor rows the point was read at, when they differ from a.y() and b.y(): points moved
  // to a pinhole by a lens undistortion keep their rows' read times. Unset = a.y(), b.y().
  std::optional<double> read_row_a;
  std::optional<double> read_row_b;
};

struct FramePairMatches {
  std::size_t frame_a = 0;  // indices into SyncProblem::frames
  std::size_t frame_b = 0;
  std::vector<PointMatch> points;
};

// What the caller measured: the gyro (in any axes; the map to the image frame is applied or
// searched), the frame timings on the video clock, the intrinsics, and correspondences.
struct SyncProblem {
  std::vector<GyroSample> gyro;
  std::vector<FrameTiming> frames;
  Intrinsics intrinsics;
  std::vector<FramePairMatches> pairs;
};

enum class AxisSearch {
  kFixed,     // use SyncOptions::axis_map
  kProper24,  // the 24 rotations of the axes
  kAll48,     // also the 24 reflections (a log whose rate sign is opposite to dvs's convention)
};

// Model: a point of frame a at row y_a was seen at gyro time
//   t = t_start_a + offset + readout * y_a / H,
// likewise for frame b at its measured row y_b; it moves as x_b = K R(t_a -> t_b) K^-1 x_a with
// R the camera rotation integrated from the mapped rates M omega (docs/architecture.md §4.1
// convention), computed as M R_dev M^T with R_dev integrated from +omega (det M = +1) or -omega
// (det M = -1, since M [v]x M^T = -[M v]x for a reflection), so M and -M are told apart. The cost
// is the mean Huber loss of |predicted - measured| over the kept points; with trim_fraction < 1
// only that fraction of smallest residuals counts (outliers from moving objects and bad tracks).
struct SyncOptions {
  TimeNs offset_min_ns = -200'000'000;
  TimeNs offset_max_ns = 200'000'000;
  TimeNs coarse_step_ns = 2'000'000;
  TimeNs offset_tolerance_ns = 10'000;  // golden-section stops below this bracket

  bool estimate_readout = false;
  TimeNs readout_min_ns = 0;
  TimeNs readout_max_ns = 50'000'000;
  TimeNs readout_tolerance_ns = 20'000;
  // Readout to use (or to start from). Negative: each frame's own FrameTiming::readout_ns.
  TimeNs readout_ns = -1;

  AxisSearch axis_search = AxisSearch::kFixed;
  Eigen::Matrix3d axis_map = Eigen::Matrix3d::Identity();

  double huber_px = 2.0;
  double trim_fraction = 0.9;  // in (0, 1]
  // At most this many points per pair take part in the coarse axis/offset search (evenly
  // sampled, deterministic); refinement uses them all.
  std::size_t coarse_points_per_pair = 40;
};

struct SyncResult {
  TimeNs offset_ns = 0;   // gyro time = video time + offset
  TimeNs readout_ns = 0;  // the readout used (estimated or given); -1 when per-frame
  Eigen::Matrix3d axis_map = Eigen::Matrix3d::Identity();
  double cost = 0.0;
  double median_px = 0.0;              // median |predicted - measured| at the estimate
  double median_px_initial = 0.0;      // at offset 0, the initial readout and options.axis_map
  double median_px_no_rotation = 0.0;  // with no rotation at all (how much the image moved)
  std::vector<double> axis_map_costs;  // best coarse cost per candidate map (search order)
  std::size_t points_used = 0;
  // The coarse grid's best offset was its first or last point: the cost may still fall beyond
  // the search range, and the offset is no measurement (sync_evidence.hpp).
  bool offset_at_search_edge = false;
};

// Residuals (px) of every point for the given parameters, in pair/point order. readout_ns < 0
// takes each frame's own readout.
std::vector<double> sync_residuals(const SyncProblem& problem, TimeNs offset_ns, TimeNs readout_ns,
                                   const Eigen::Matrix3d& axis_map);

// Estimates offset (and optionally readout and axis map). Throws std::invalid_argument for an
// empty problem, frame indices out of range, or options that make no sense.
SyncResult estimate_time_sync(const SyncProblem& problem, const SyncOptions& options = {});

// Golden-section minimization of f over [lo, hi] to a bracket below tol (f assumed unimodal
// there); returns the best point seen.
double golden_section_minimize(const std::function<double(double)>& f, double lo, double hi,
                               double tol);

double median_of(std::vector<double> values);

}  // namespace dvs::core
