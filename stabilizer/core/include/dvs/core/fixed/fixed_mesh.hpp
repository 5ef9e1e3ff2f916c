#pragma once

// Integer-only rolling-shutter warp mesh (the fixed-point twin of warp_mesh.hpp, same formulas and
// vertex layout). <cstdint>-level only; compiled with -mgeneral-regs-only on aarch64.
//
// Pixel coordinates, focal lengths, principal point and OIS offsets are Q20.12 in int32:
// value = raw / 4096 px, range ±524 288 px, resolution 1/4096 px. Rotations are Q2.30.
// Internally, normalized camera rays are Q.30 in int64 and products are taken in 128 bits, so
// the only visible rounding is the final division to Q20.12 (≤ 1/8192 px) plus the Q2.30
// quaternions' own (≈ f·2^−30 ≈ 1.4e−6 px at f = 1512).

#include <cstdint>
#include <span>

#include "dvs/core/fixed/fixed_lens.hpp"
#include "dvs/core/fixed/fixed_quat.hpp"

namespace dvs::core::fx {

inline constexpr int kPixelFracBits = 12;
inline constexpr std::int32_t kPixelOne = std::int32_t{1} << kPixelFracBits;

struct PointQ12 {
  std::int32_t x = 0;
  std::int32_t y = 0;
};

struct FixedIntrinsics {
  std::int32_t fx = 0;  // Q20.12
  std::int32_t fy = 0;
  std::int32_t cx = 0;
  std::int32_t cy = 0;
  std::int32_t width = 0;  // whole pixels
  std::int32_t height = 0;
};

struct FixedRowPose {
  QuatQ30 q;
  std::int32_t ox = 0;  // Q20.12
  std::int32_t oy = 0;
};

struct FixedMeshParams {
  int rows = 12;
  int cols = 12;
  std::int32_t zoom_q28 = std::int32_t{1} << 28;  // Q4.28 crop factor for K_v, in (0, 8)
  int max_inverse_iterations = 6;
  std::int32_t inverse_tolerance_q12 = 4;  // ≈ 0.001 px
};

enum class FixedMeshError : std::uint8_t {
  kOk,
  kBadParams,      // rows or cols < 2, zoom <= 0, iterations < 0, tolerance <= 0
  kBadIntrinsics,  // width, height, fx, fy <= 0, or K_v's focal overflows Q20.12
  kBadSize,        // no row poses, or the output span is not rows·cols
};

// What happened to the vertices of one mesh. A vertex whose ray points behind (or within ~0.1°
// of the plane of) the target camera is set to the nearest representable coordinate in the
// direction of the ray and counted in `behind`; one whose coordinate leaves Q20.12 is clamped
// to ±2^31−1 raw and counted in `saturated`. Nothing overflows silently.
struct FixedMeshReport {
  FixedMeshError error = FixedMeshError::kOk;
  int saturated = 0;
  int behind = 0;
  int unconverged = 0;  // inverse only
  // Through a lens (FixedLensSetup): vertices whose ray the lens cannot image, or whose pixel
  // its inverse did not converge for. They are placed 4·max(W, H) px from the principal point
  // in the ray's direction, as RollingShutterWarp does, so the renderer shows border there.
  int outside_lens = 0;
};

// The mesh through a lens model, as RollingShutterWarp(LensModel, params, output): input pixel
// -> ray through `input` (its principal point moved by the OIS offset) -> rotation -> the
// output camera: the pinhole K_v (output_same_lens false) or `input` with its focal lengths
// times zoom. A pinhole input with a pinhole output is the plain mesh above, bit for bit.
struct FixedLensSetup {
  FixedLens input;
  bool output_same_lens = false;
};

// Grid vertex (i, j): x = W·j/(cols − 1), y = H·i/(rows − 1), rounded to Q20.12.
PointQ12 fixed_vertex(const FixedIntrinsics& k, const FixedMeshParams& params, int i, int j);

// Forward mesh (input vertex → output), row-major rows·cols. Row poses are sampled evenly over
// the readout as in RollingShutterWarp::set_frame (pose s at row H·s/(N − 1); N = 1 global).
FixedMeshReport fixed_forward_mesh(const FixedIntrinsics& k, const FixedMeshParams& params,
                                   std::span<const FixedRowPose> row_poses,
                                   const QuatQ30& virtual_pose, std::span<PointQ12> out);

// Inverse mesh (output vertex → input pixel), with the mid-row inverse and secant steps on the
// row exactly as RollingShutterWarp::inverse.
FixedMeshReport fixed_inverse_mesh(const FixedIntrinsics& k, const FixedMeshParams& params,
                                   std::span<const FixedRowPose> row_poses,
                                   const QuatQ30& virtual_pose, std::span<PointQ12> out);

// One point each way (for tests and for a caller that wants a denser map).
FixedMeshReport fixed_forward_point(const FixedIntrinsics& k, const FixedMeshParams& params,
                                    std::span<const FixedRowPose> row_poses,
                                    const QuatQ30& virtual_pose, PointQ12 input, PointQ12& out);
FixedMeshReport fixed_inverse_point(const FixedIntrinsics& k, const FixedMeshParams& params,
                                    std::span<const FixedRowPose> row_poses,
                                    const QuatQ30& virtual_pose, PointQ12 output, PointQ12& out);

// The same four through a lens model.
FixedMeshReport fixed_forward_mesh(const FixedIntrinsics& k, const FixedMeshParams& params,
                                   const FixedLensSetup& lens,
                                   std::span<const FixedRowPose> row_poses,
                                   const QuatQ30& virtual_pose, std::span<PointQ12> out);
FixedMeshReport fixed_inverse_mesh(const FixedIntrinsics& k, const FixedMeshParams& params,
                                   const FixedLensSetup& lens,
                                   std::span<const FixedRowPose> row_poses,
                                   const QuatQ30& virtual_pose, std::span<PointQ12> out);
FixedMeshReport fixed_forward_point(const FixedIntrinsics& k, const FixedMeshParams& params,
                                    const FixedLensSetup& lens,
                                    std::span<const FixedRowPose> row_poses,
                                    const QuatQ30& virtual_pose, PointQ12 input, PointQ12& out);
FixedMeshReport fixed_inverse_point(const FixedIntrinsics& k, const FixedMeshParams& params,
                                    const FixedLensSetup& lens,
                                    std::span<const FixedRowPose> row_poses,
                                    const QuatQ30& virtual_pose, PointQ12 output, PointQ12& out);

}  // namespace dvs::core::fx
