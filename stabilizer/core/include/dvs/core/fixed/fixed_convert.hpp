#pragma once

// Conversions between the double pipeline and the integer-only one. These are the only places
// where floating point meets the fixed-point types; they live in their own (float) sources.

#include <cstdint>

#include "dvs/core/fixed/fixed_gyro_integration.hpp"
#include "dvs/core/fixed/fixed_lens.hpp"
#include "dvs/core/fixed/fixed_mesh.hpp"
#include "dvs/core/fixed/fixed_quat.hpp"
#include "dvs/core/lens/lens_model.hpp"
#include "dvs/core/mesh/warp_mesh.hpp"
#include "dvs/core/quaternion.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core::fx {

// Rounds to nearest. Values outside the format saturate and set *saturated (when given);
// NaN throws std::invalid_argument (it has no nearest value).
std::int32_t to_q30(double v, bool* saturated = nullptr);
std::int32_t rate_to_q25(double rad_per_s, bool* saturated = nullptr);
std::int32_t pixels_to_q12(double px, bool* saturated = nullptr);

double from_q30(std::int32_t v);
double rate_from_q25(std::int32_t v);
double pixels_from_q12(std::int32_t v);

// Unit quaternion → Q2.30 (normalized first, so it never saturates); throws on a non-finite or
// zero quaternion.
QuatQ30 to_fixed(const Quat& q);
Quat to_double(const QuatQ30& q);

// Gyro sample → Q7.25 rates (per axis ±64 rad/s; beyond saturates and sets *saturated).
GyroSampleQ to_fixed(const GyroSample& s, bool* saturated = nullptr);
OisSampleQ to_fixed(const OisSample& s, bool* saturated = nullptr);
FixedIntrinsics to_fixed(const Intrinsics& k, bool* saturated = nullptr);
FixedRowPose to_fixed(const RowPose& p, bool* saturated = nullptr);
// zoom → Q4.28 (saturating at 8) with the other mesh parameters copied; tolerance px → Q20.12 (at
// least 1 LSB).
FixedMeshParams to_fixed(const WarpMeshParams& p);

// A lens model's distortion in Q.30 (its intrinsics go through to_fixed(Intrinsics)). Throws
// std::invalid_argument when a coefficient or the valid radius does not fit ±2^32 (in Q.30,
// int64), or when the fisheye field is wider than pi. The Newton tolerance is Q.30's 4 LSB.
FixedLens to_fixed(const LensModel& lens);
FixedLensSetup to_fixed(const LensModel& lens, LensOutput output);

PointQ12 to_fixed(const MeshPoint& p, bool* saturated = nullptr);
MeshPoint to_double(const PointQ12& p);

}  // namespace dvs::core::fx
