#include "dvs/core/mesh/warp_mesh.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dvs/core/geometry/quat_interpolation.hpp"

namespace dvs::core {
namespace {

Eigen::Matrix3d camera(double fx, double fy, double cx, double cy) {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Matrix3d camera_inverse(double fx, double fy, double cx, double cy) {
  Eigen::Matrix3d k;
  k << 1 / fx, 0, -cx / fx, 0, 1 / fy, -cy / fy, 0, 0, 1;
  return k;
}

MeshPoint apply(const Eigen::Matrix3d& h, const MeshPoint& p) {
  const Eigen::Vector3d v = h * Eigen::Vector3d(p.x, p.y, 1.0);
  return {v.x() / v.z(), v.y() / v.z()};
}

// Where a ray the lens cannot image lands: far outside the frame in its own direction, so the
// renderer shows border there instead of a wrong pixel.
MeshPoint far_outside(const Intrinsics& k, const Eigen::Vector3d& ray) {
  Eigen::Vector2d d(ray.x(), ray.y());
  const double n = d.norm();
  d = n > 0.0 ? Eigen::Vector2d(d / n) : Eigen::Vector2d(1.0, 0.0);
  const double far = 4.0 * std::max(k.width, k.height);
  return {k.cx + far * d.x(), k.cy + far * d.y()};
}

}  // namespace

const char* to_string(LensOutput output) {
  return output == LensOutput::kSameLens ? "same" : "pinhole";
}

void WarpMeshParams::validate() const {
  if (rows < 2 || cols < 2 || !(zoom > 0.0) || !std::isfinite(zoom) || max_inverse_iterations < 0 ||
      !(inverse_tolerance_px > 0.0)) {
    throw std::invalid_argument(
        "WarpMeshParams: need rows, cols >= 2, zoom > 0, iterations >= 0 "
        "and tolerance > 0; got " +
        std::to_string(rows) + "x" + std::to_string(cols) + ", zoom " + std::to_string(zoom));
  }
}

RollingShutterWarp::RollingShutterWarp(const Intrinsics& intrinsics, const WarpMeshParams& params)
    : k_(intrinsics), params_(params) {
  params_.validate();
  if (k_.width <= 0 || k_.height <= 0 || !(k_.fx > 0.0) || !(k_.fy > 0.0) ||
      !std::isfinite(k_.cx) || !std::isfinite(k_.cy)) {
    throw std::invalid_argument("RollingShutterWarp: intrinsics need width, height, fx, fy > 0");
  }
  kv_ = camera(params_.zoom * k_.fx, params_.zoom * k_.fy, k_.cx, k_.cy);
  kv_inv_ = camera_inverse(params_.zoom * k_.fx, params_.zoom * k_.fy, k_.cx, k_.cy);
  samples_.assign(1, RowPose{});
  lens_ = LensModel::pinhole(k_);
  out_lens_ = lens_.zoomed(params_.zoom);
}

RollingShutterWarp::RollingShutterWarp(const LensModel& lens, const WarpMeshParams& params,
                                       LensOutput output)
    : RollingShutterWarp(lens.intrinsics(), params) {
  lens_ = lens;
  out_lens_ = output == LensOutput::kSameLens ? lens.zoomed(params_.zoom)
                                              : LensModel::pinhole(k_).zoomed(params_.zoom);
  lens_path_ = !(lens.is_pinhole() && output == LensOutput::kPinhole);
}

void RollingShutterWarp::set_frame(std::span<const RowPose> row_poses, const Quat& virtual_pose) {
  if (row_poses.empty()) {
    throw std::invalid_argument("RollingShutterWarp::set_frame: need at least one row pose");
  }
  samples_.assign(row_poses.begin(), row_poses.end());
  virtual_ = virtual_pose;
}

RowPose RollingShutterWarp::pose_at_row(double y) const {
  const std::size_t n = samples_.size();
  if (n == 1) {
    return samples_[0];
  }
  const double s = std::clamp(y / k_.height, 0.0, 1.0) * static_cast<double>(n - 1);
  const auto lo = std::min(static_cast<std::size_t>(s), n - 2);
  const double u = s - static_cast<double>(lo);
  const RowPose& a = samples_[lo];
  const RowPose& b = samples_[lo + 1];
  if (u == 0.0) {
    return a;
  }
  return {nlerp(a.q, b.q, u), a.ox + u * (b.ox - a.ox), a.oy + u * (b.oy - a.oy)};
}

Eigen::Matrix3d RollingShutterWarp::row_homography(double y) const {
  const RowPose p = pose_at_row(y);
  const Quat rel = virtual_ * conjugate(p.q);
  return kv_ * to_rotation_matrix(rel) * camera_inverse(k_.fx, k_.fy, k_.cx + p.ox, k_.cy + p.oy);
}

Eigen::Matrix3d RollingShutterWarp::row_inverse_homography(double y) const {
  const RowPose p = pose_at_row(y);
  const Quat rel = p.q * conjugate(virtual_);
  return camera(k_.fx, k_.fy, k_.cx + p.ox, k_.cy + p.oy) * to_rotation_matrix(rel) * kv_inv_;
}

MeshPoint RollingShutterWarp::forward(const MeshPoint& input) const {
  if (lens_path_) {
    bool ok = true;
    return lens_forward(input, &ok);
  }
  return apply(row_homography(input.y), input);
}

MeshPoint RollingShutterWarp::lens_forward(const MeshPoint& input, bool* ok) const {
  const RowPose p = pose_at_row(input.y);
  const Unprojection u = lens_.shifted(p.ox, p.oy).unproject({input.x, input.y});
  const Eigen::Vector3d ray = to_rotation_matrix(virtual_ * conjugate(p.q)) * u.ray;
  const auto out = out_lens_.project(ray);
  *ok = u.converged && out.has_value();
  if (!out) {
    return far_outside(k_, ray);
  }
  return {out->x(), out->y()};
}

Eigen::Vector3d RollingShutterWarp::output_ray(const MeshPoint& output, bool* ok) const {
  const Unprojection u = out_lens_.unproject({output.x, output.y});
  *ok = u.converged;
  return u.ray;
}

MeshPoint RollingShutterWarp::lens_inverse_at_row(double y, const Eigen::Vector3d& out_ray,
                                                  bool* ok) const {
  const RowPose p = pose_at_row(y);
  const Eigen::Vector3d ray = to_rotation_matrix(p.q * conjugate(virtual_)) * out_ray;
  const auto in = lens_.shifted(p.ox, p.oy).project(ray);
  if (!in) {
    *ok = false;
    return far_outside(k_, ray);
  }
  return {in->x(), in->y()};
}

InverseResult RollingShutterWarp::inverse(const MeshPoint& output) const {
  if (!lens_path_) {
    return solve_row([&](double y) { return apply(row_inverse_homography(y), output); });
  }
  bool ok = true;
  const Eigen::Vector3d ray = output_ray(output, &ok);
  bool imaged = true;
  InverseResult r = solve_row([&](double y) {
    bool row_ok = true;
    const MeshPoint p = lens_inverse_at_row(y, ray, &row_ok);
    imaged = row_ok;  // of the last row evaluated: the one the answer comes from
    return p;
  });
  r.converged = r.converged && ok && imaged;
  return r;
}

template <typename RowInverse>
InverseResult RollingShutterWarp::solve_row(RowInverse&& at_row) const {
  // Solve g(y) = y_in(y) − y = 0, where y_in(y) is the row of the input pixel that row y's own
  // inverse map gives. Plain fixed-point iteration contracts only by the rolling-shutter
  // shear per frame (≈ 0.2 at 4 rad/s), so secant steps are used: g is nearly linear in y.
  InverseResult r;
  double y_prev = 0.5 * k_.height;
  r.p = at_row(y_prev);
  if (samples_.size() == 1) {
    r.converged = true;
    return r;
  }
  double g_prev = r.p.y - y_prev;
  double y = r.p.y;
  for (int it = 0; it < params_.max_inverse_iterations; ++it) {
    r.p = at_row(y);
    r.iterations = it + 1;
    const double g = r.p.y - y;
    if (std::abs(g) < params_.inverse_tolerance_px) {
      r.converged = true;
      break;
    }
    const double slope = g - g_prev;
    const double y_next = std::abs(slope) > 1e-12 ? y - g * (y - y_prev) / slope : r.p.y;
    y_prev = y;
    g_prev = g;
    y = y_next;
  }
  return r;
}

MeshPoint RollingShutterWarp::vertex(int i, int j) const {
  return {k_.width * static_cast<double>(j) / (params_.cols - 1),
          k_.height * static_cast<double>(i) / (params_.rows - 1)};
}

void RollingShutterWarp::forward_mesh(std::span<MeshPoint> out) const {
  if (out.size() != vertex_count()) {
    throw std::invalid_argument("forward_mesh: output has " + std::to_string(out.size()) +
                                " vertices, expected " + std::to_string(vertex_count()));
  }
  if (lens_path_) {
    for (int i = 0; i < params_.rows; ++i) {
      for (int j = 0; j < params_.cols; ++j) {
        out[static_cast<std::size_t>(i * params_.cols + j)] = forward(vertex(i, j));
      }
    }
    return;
  }
  for (int i = 0; i < params_.rows; ++i) {
    const MeshPoint row_start = vertex(i, 0);
    const Eigen::Matrix3d h = row_homography(row_start.y);
    for (int j = 0; j < params_.cols; ++j) {
      out[static_cast<std::size_t>(i * params_.cols + j)] = apply(h, vertex(i, j));
    }
  }
}

int RollingShutterWarp::inverse_mesh(std::span<MeshPoint> out) const {
  if (out.size() != vertex_count()) {
    throw std::invalid_argument("inverse_mesh: output has " + std::to_string(out.size()) +
                                " vertices, expected " + std::to_string(vertex_count()));
  }
  int unconverged = 0;
  for (int i = 0; i < params_.rows; ++i) {
    for (int j = 0; j < params_.cols; ++j) {
      const InverseResult r = inverse(vertex(i, j));
      out[static_cast<std::size_t>(i * params_.cols + j)] = r.p;
      unconverged += r.converged ? 0 : 1;
    }
  }
  return unconverged;
}

namespace {

template <typename OisLookupFn>
int sample_rows(const PoseSource& real, OisLookupFn&& ois, const FrameTiming& frame,
                std::span<RowPose> out) {
  if (out.empty()) {
    throw std::invalid_argument("sample_row_poses: need at least one output row pose");
  }
  int missing = 0;
  const auto n = static_cast<std::int64_t>(out.size());
  for (std::int64_t s = 0; s < n; ++s) {
    const TimeNs t = n == 1 ? frame.t_start_ns : frame.t_start_ns + frame.readout_ns * s / (n - 1);
    const PoseLookup q = real.at(t);
    const OisLookup o = ois(t);
    missing += q.inside() ? 0 : 1;
    missing += (o.status == LookupStatus::kInside || o.status == LookupStatus::kEmpty) ? 0 : 1;
    out[static_cast<std::size_t>(s)] = {q.q, o.ox, o.oy};
  }
  return missing;
}

}  // namespace

int sample_row_poses(const PoseSource& real, std::span<const OisSample> ois,
                     const FrameTiming& frame, std::span<RowPose> out) {
  return sample_rows(
      real, [&](TimeNs t) { return ois_at(ois, t); }, frame, out);
}

int sample_row_poses(const PoseSource& real, const OisQueue& ois, const FrameTiming& frame,
                     std::span<RowPose> out) {
  return sample_rows(
      real, [&](TimeNs t) { return ois.at(t); }, frame, out);
}

}  // namespace dvs::core
