// Integer-only: compiled with -mgeneral-regs-only on aarch64. Include nothing that brings in
// floating point.
#include "dvs/core/fixed/fixed_mesh.hpp"

#include "fixed_int128.hpp"

namespace dvs::core::fx {
namespace {

struct Camera {
  std::int64_t fx, fy, cx, cy;      // Q.12
  const FixedLens* lens = nullptr;  // null: pinhole (the plain mesh's exact arithmetic)
  std::int64_t far_q12 = 0;         // where an unimageable ray lands: 4·max(W, H) px
};

struct Ray {
  int128 x, y, z;  // Q.30
};

struct Setup {
  Camera input;  // principal point without OIS
  Camera output;
  std::int64_t height_q12 = 0;
};

FixedMeshError check(const FixedIntrinsics& k, const FixedMeshParams& p, std::size_t poses,
                     const FixedLensSetup* lens, Setup& s) {
  if (p.rows < 2 || p.cols < 2 || p.zoom_q28 <= 0 || p.max_inverse_iterations < 0 ||
      p.inverse_tolerance_q12 <= 0) {
    return FixedMeshError::kBadParams;
  }
  if (k.width <= 0 || k.height <= 0 || k.fx <= 0 || k.fy <= 0) {
    return FixedMeshError::kBadIntrinsics;
  }
  const std::int64_t fxv = round_shift30(std::int64_t{k.fx} * p.zoom_q28 * 4);
  const std::int64_t fyv = round_shift30(std::int64_t{k.fy} * p.zoom_q28 * 4);
  if (fxv <= 0 || fyv <= 0 || fxv > INT32_MAX || fyv > INT32_MAX) {
    return FixedMeshError::kBadIntrinsics;
  }
  if (poses == 0) {
    return FixedMeshError::kBadSize;
  }
  s.input = {k.fx, k.fy, k.cx, k.cy};
  s.output = {fxv, fyv, k.cx, k.cy};
  if (lens && !(lens->input.kind == FixedLensKind::kPinhole && !lens->output_same_lens)) {
    const std::int64_t far = (std::int64_t{k.width > k.height ? k.width : k.height} * 4)
                             << kPixelFracBits;
    s.input.lens = &lens->input;
    s.input.far_q12 = far;
    s.output.far_q12 = far;
    // The pinhole output keeps the plain projection (and its behind test) for an undistorted
    // output; the same lens zoomed otherwise.
    s.output.lens = lens->output_same_lens ? &lens->input : nullptr;
    if (!s.output.lens) {
      static constexpr FixedLens kPinhole{};
      s.output.lens = &kPinhole;
    }
  }
  s.height_q12 = std::int64_t{k.height} << kPixelFracBits;
  return FixedMeshError::kOk;
}

// Pose at fraction num/den of the readout (clamped to [0, 1]).
FixedRowPose pose_at(std::span<const FixedRowPose> poses, std::int64_t num, std::int64_t den) {
  const auto n = static_cast<std::int64_t>(poses.size());
  if (n == 1) {
    return poses[0];
  }
  num = num < 0 ? 0 : (num > den ? den : num);
  const int128 s = int128{num} * (n - 1);
  auto lo = static_cast<std::int64_t>(s / den);
  if (lo > n - 2) {
    lo = n - 2;
  }
  const int128 rem = s - int128{lo} * den;
  const FixedRowPose& a = poses[static_cast<std::size_t>(lo)];
  if (rem == 0) {
    return a;
  }
  const FixedRowPose& b = poses[static_cast<std::size_t>(lo + 1)];
  const auto u = static_cast<std::int32_t>(round_div(rem << kQuatFracBits, den));
  auto lerp = [&](std::int32_t va, std::int32_t vb) {
    return static_cast<std::int32_t>(va + round_div((int128{vb} - va) * rem, den));
  };
  return {nlerp(a.q, b.q, u), lerp(a.ox, b.ox), lerp(a.oy, b.oy)};
}

Ray unproject(const Camera& c, PointQ12 p, FixedMeshReport& report) {
  const int128 xd = round_div((int128{p.x} - c.cx) << kQuatFracBits, c.fx);
  const int128 yd = round_div((int128{p.y} - c.cy) << kQuatFracBits, c.fy);
  if (!c.lens || c.lens->kind == FixedLensKind::kPinhole) {
    return {xd, yd, int128{1} << kQuatFracBits};
  }
  // Pixels are within ±2^19 px of a principal point, so |xd| < 2^50 / f: inside the lens's
  // ±2^40 for any focal length above 1/1024 px.
  const FixedUnprojection u =
      fixed_undistort(*c.lens, static_cast<std::int64_t>(xd), static_cast<std::int64_t>(yd));
  report.outside_lens += u.converged ? 0 : 1;
  return {u.x, u.y, u.z};
}

Ray rotate(const Mat3Q30& r, const Ray& v) {
  auto row = [&](int i) {
    return round_shift(v.x * r.m[3 * i] + v.y * r.m[3 * i + 1] + v.z * r.m[3 * i + 2],
                       kQuatFracBits);
  };
  return {row(0), row(1), row(2)};
}

std::int32_t saturate_count(int128 v, bool& saturated) {
  if (v > INT32_MAX || v < INT32_MIN) {
    saturated = true;
    return v > INT32_MAX ? INT32_MAX : INT32_MIN;
  }
  return static_cast<std::int32_t>(v);
}

int128 abs128(int128 v) {
  return v < 0 ? -v : v;
}

// Projects a ray with camera c; flags rays behind or nearly in the camera plane (|x|/z or
// |y|/z > 1024, i.e. beyond ±1024 focal lengths, always far outside Q20.12 for real cameras).
PointQ12 project_lens(const Camera& c, const Ray& v, FixedMeshReport& report);

PointQ12 project(const Camera& c, const Ray& v, FixedMeshReport& report) {
  if (c.lens) {
    return project_lens(c, v, report);
  }
  const int128 lateral = abs128(v.x) > abs128(v.y) ? abs128(v.x) : abs128(v.y);
  if (v.z <= 0 || lateral >= (v.z << 10)) {
    ++report.behind;
    return {v.x >= 0 ? INT32_MAX : INT32_MIN, v.y >= 0 ? INT32_MAX : INT32_MIN};
  }
  bool saturated = false;
  // Q.12 · Q.30 / Q.30 = Q.12; |x/z| <= 1024 and f < 2^31 keep the numerator below 2^103.
  const PointQ12 p{saturate_count(c.cx + round_div(c.fx * v.x, v.z), saturated),
                   saturate_count(c.cy + round_div(c.fy * v.y, v.z), saturated)};
  report.saturated += saturated ? 1 : 0;
  return p;
}

// Through a lens model: the ray's distorted normalized point, then the intrinsics. A ray the lens
// cannot image lands far_q12 from the principal point in its own direction.
PointQ12 project_lens(const Camera& c, const Ray& v, FixedMeshReport& report) {
  // Rotated rays are Q.30 of at most ~1024 focal lengths (|v| < 2^41): well inside int64.
  std::int64_t xd = 0, yd = 0;
  bool saturated = false;
  if (!fixed_distort_ray(*c.lens, static_cast<std::int64_t>(v.x), static_cast<std::int64_t>(v.y),
                         static_cast<std::int64_t>(v.z), xd, yd)) {
    ++report.outside_lens;
    const auto n2 = static_cast<uint128>(v.x * v.x + v.y * v.y);
    const auto n = static_cast<std::int64_t>(
        fixed_isqrt(static_cast<std::uint64_t>(n2 >> 64), static_cast<std::uint64_t>(n2)));
    const int128 dx = n > 0 ? round_div(v.x * c.far_q12, n) : int128{c.far_q12};
    const int128 dy = n > 0 ? round_div(v.y * c.far_q12, n) : 0;
    return {saturate_count(c.cx + dx, saturated), saturate_count(c.cy + dy, saturated)};
  }
  const PointQ12 p{saturate_count(c.cx + round_shift(int128{c.fx} * xd, kQuatFracBits), saturated),
                   saturate_count(c.cy + round_shift(int128{c.fy} * yd, kQuatFracBits), saturated)};
  report.saturated += saturated ? 1 : 0;
  return p;
}

Mat3Q30 relative_rotation(const QuatQ30& a, const QuatQ30& b_conj_of) {
  QuatQ30 rel = mul(a, conjugate(b_conj_of));
  normalize(rel);
  return to_rotation_matrix(rel);
}

Camera with_ois(const Camera& c, const FixedRowPose& p) {
  return {c.fx, c.fy, c.cx + p.ox, c.cy + p.oy, c.lens, c.far_q12};
}

PointQ12 forward_with(const Setup& s, const FixedRowPose& pose, const QuatQ30& v, PointQ12 in,
                      FixedMeshReport& report) {
  const Mat3Q30 r = relative_rotation(v, pose.q);  // R(V)·R(q)⁻¹
  return project(s.output, rotate(r, unproject(with_ois(s.input, pose), in, report)), report);
}

PointQ12 inverse_with(const Setup& s, const FixedRowPose& pose, const QuatQ30& v, PointQ12 out,
                      FixedMeshReport& report) {
  const Mat3Q30 r = relative_rotation(pose.q, v);  // R(q)·R(V)⁻¹
  return project(with_ois(s.input, pose), rotate(r, unproject(s.output, out, report)), report);
}

PointQ12 inverse_point(const Setup& s, const FixedMeshParams& params,
                       std::span<const FixedRowPose> poses, const QuatQ30& v, PointQ12 out,
                       FixedMeshReport& report) {
  // Secant iteration on the source row, as RollingShutterWarp::inverse; only the final
  // evaluation's flags are reported.
  FixedMeshReport scratch;
  std::int64_t y_prev = s.height_q12 / 2;
  PointQ12 p = inverse_with(s, pose_at(poses, y_prev, s.height_q12), v, out, scratch);
  if (poses.size() == 1) {
    report.behind += scratch.behind;
    report.saturated += scratch.saturated;
    report.outside_lens += scratch.outside_lens;
    return p;
  }
  std::int64_t g_prev = std::int64_t{p.y} - y_prev;
  std::int64_t y = p.y;
  bool converged = false;
  for (int it = 0; it < params.max_inverse_iterations; ++it) {
    scratch = {};
    p = inverse_with(s, pose_at(poses, y, s.height_q12), v, out, scratch);
    const std::int64_t g = std::int64_t{p.y} - y;
    if ((g < 0 ? -g : g) < params.inverse_tolerance_q12) {
      converged = true;
      break;
    }
    const std::int64_t slope = g - g_prev;
    const std::int64_t y_next =
        slope != 0 ? static_cast<std::int64_t>(y - round_div(int128{g} * (y - y_prev), slope))
                   : p.y;
    y_prev = y;
    g_prev = g;
    // Keep the row estimate bounded (a wild secant step cannot overflow later arithmetic).
    const std::int64_t limit = std::int64_t{1} << 40;
    y = y_next > limit ? limit : (y_next < -limit ? -limit : y_next);
  }
  report.behind += scratch.behind;
  report.saturated += scratch.saturated;
  report.outside_lens += scratch.outside_lens;
  report.unconverged += converged ? 0 : 1;
  return p;
}

}  // namespace

PointQ12 fixed_vertex(const FixedIntrinsics& k, const FixedMeshParams& params, int i, int j) {
  return {static_cast<std::int32_t>(
              round_div((int128{k.width} * j) << kPixelFracBits, params.cols - 1)),
          static_cast<std::int32_t>(
              round_div((int128{k.height} * i) << kPixelFracBits, params.rows - 1))};
}

FixedMeshReport fixed_forward_mesh(const FixedIntrinsics& k, const FixedMeshParams& params,
                                   const FixedLensSetup& lens,
                                   std::span<const FixedRowPose> row_poses,
                                   const QuatQ30& virtual_pose, std::span<PointQ12> out) {
  FixedMeshReport report;
  Setup s;
  report.error = check(k, params, row_poses.size(), &lens, s);
  if (report.error == FixedMeshError::kOk &&
      out.size() != static_cast<std::size_t>(params.rows) * static_cast<std::size_t>(params.cols)) {
    report.error = FixedMeshError::kBadSize;
  }
  if (report.error != FixedMeshError::kOk) {
    return report;
  }
  for (int i = 0; i < params.rows; ++i) {
    const FixedRowPose pose = pose_at(row_poses, i, params.rows - 1);
    const Mat3Q30 r = relative_rotation(virtual_pose, pose.q);
    const Camera in = with_ois(s.input, pose);
    for (int j = 0; j < params.cols; ++j) {
      out[static_cast<std::size_t>(i * params.cols + j)] = project(
          s.output, rotate(r, unproject(in, fixed_vertex(k, params, i, j), report)), report);
    }
  }
  return report;
}

FixedMeshReport fixed_inverse_mesh(const FixedIntrinsics& k, const FixedMeshParams& params,
                                   const FixedLensSetup& lens,
                                   std::span<const FixedRowPose> row_poses,
                                   const QuatQ30& virtual_pose, std::span<PointQ12> out) {
  FixedMeshReport report;
  Setup s;
  report.error = check(k, params, row_poses.size(), &lens, s);
  if (report.error == FixedMeshError::kOk &&
      out.size() != static_cast<std::size_t>(params.rows) * static_cast<std::size_t>(params.cols)) {
    report.error = FixedMeshError::kBadSize;
  }
  if (report.error != FixedMeshError::kOk) {
    return report;
  }
  for (int i = 0; i < params.rows; ++i) {
    for (int j = 0; j < params.cols; ++j) {
      out[static_cast<std::size_t>(i * params.cols + j)] =
          inverse_point(s, params, row_poses, virtual_pose, fixed_vertex(k, params, i, j), report);
    }
  }
  return report;
}

FixedMeshReport fixed_forward_point(const FixedIntrinsics& k, const FixedMeshParams& params,
                                    const FixedLensSetup& lens,
                                    std::span<const FixedRowPose> row_poses,
                                    const QuatQ30& virtual_pose, PointQ12 input, PointQ12& out) {
  FixedMeshReport report;
  Setup s;
  report.error = check(k, params, row_poses.size(), &lens, s);
  if (report.error == FixedMeshError::kOk) {
    out = forward_with(s, pose_at(row_poses, input.y, s.height_q12), virtual_pose, input, report);
  }
  return report;
}

FixedMeshReport fixed_inverse_point(const FixedIntrinsics& k, const FixedMeshParams& params,
                                    const FixedLensSetup& lens,
                                    std::span<const FixedRowPose> row_poses,
                                    const QuatQ30& virtual_pose, PointQ12 output, PointQ12& out) {
  FixedMeshReport report;
  Setup s;
  report.error = check(k, params, row_poses.size(), &lens, s);
  if (report.error == FixedMeshError::kOk) {
    out = inverse_point(s, params, row_poses, virtual_pose, output, report);
  }
  return report;
}

// Without a lens: the pinhole of `k` in and out.
FixedMeshReport fixed_forward_mesh(const FixedIntrinsics& k, const FixedMeshParams& params,
                                   std::span<const FixedRowPose> row_poses,
                                   const QuatQ30& virtual_pose, std::span<PointQ12> out) {
  return fixed_forward_mesh(k, params, FixedLensSetup{}, row_poses, virtual_pose, out);
}

FixedMeshReport fixed_inverse_mesh(const FixedIntrinsics& k, const FixedMeshParams& params,
                                   std::span<const FixedRowPose> row_poses,
                                   const QuatQ30& virtual_pose, std::span<PointQ12> out) {
  return fixed_inverse_mesh(k, params, FixedLensSetup{}, row_poses, virtual_pose, out);
}

FixedMeshReport fixed_forward_point(const FixedIntrinsics& k, const FixedMeshParams& params,
                                    std::span<const FixedRowPose> row_poses,
                                    const QuatQ30& virtual_pose, PointQ12 input, PointQ12& out) {
  return fixed_forward_point(k, params, FixedLensSetup{}, row_poses, virtual_pose, input, out);
}

FixedMeshReport fixed_inverse_point(const FixedIntrinsics& k, const FixedMeshParams& params,
                                    std::span<const FixedRowPose> row_poses,
                                    const QuatQ30& virtual_pose, PointQ12 output, PointQ12& out) {
  return fixed_inverse_point(k, params, FixedLensSetup{}, row_poses, virtual_pose, output, out);
}

}  // namespace dvs::core::fx
