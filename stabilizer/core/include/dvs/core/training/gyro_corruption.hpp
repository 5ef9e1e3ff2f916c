#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/sensors/sensor_log.hpp"
#include "dvs/core/training/sequence.hpp"

// A corrupted gyro for training and evaluation (issue 13): the measurement a real phone's gyro
// gives of a camera whose true motion is known. On rendered clips the gyro is exact, so the
// optical flow carries nothing the gyro lacks; with a corrupted gyro the flow (computed from the
// true images) is the only witness of the true motion between frames.
//
// Three errors, each off at 0, all in the camera frame of gyro_integration.hpp:
//  - white noise: every sample's rate gets N(0, noise²) per axis (deg/s, per sample, so its
//    effect on the integrated angle depends on the sample rate: σ_angle(t) ≈ noise·√(t·dt));
//  - a bias: N(0, bias²) per axis at the first sample (deg/s), then a random walk of
//    walk deg/s per √s (b_i = b_{i−1} + walk·√dt_i·N(0, 1) per axis);
//  - a time offset δ drawn uniformly in [−offset, offset] ms: the gyro's clock runs δ late, so
//    the sample of true time t is stamped t + δ and the measured orientation is M(t) ≈ T(t − δ).
// The measured orientation starts at the true one at the first (stamped) sample.
namespace dvs::core::training {

struct GyroCorruption {
  double noise_dps = 0.0;      // white noise, deg/s per sample, per axis
  double bias_dps = 0.0;       // initial bias, deg/s, per axis (Gaussian σ)
  double bias_walk_dps = 0.0;  // bias random walk, deg/s per √s, per axis
  double offset_ms = 0.0;      // time offset, uniform in [−offset_ms, offset_ms]
  double probability = 1.0;    // dvs_train: the share of training clips that see it
  std::uint64_t seed = 1;

  bool enabled() const {
    return probability > 0.0 &&
           (noise_dps > 0.0 || bias_dps > 0.0 || bias_walk_dps > 0.0 || offset_ms > 0.0);
  }
};

// "noise=X,bias=X,walk=X,offset=MS,seed=N,prob=P" (any subset, any order; empty: off). Throws
// std::invalid_argument naming the bad part.
GyroCorruption parse_gyro_corruption(const std::string& spec);
std::string to_string(const GyroCorruption& c);

// What one corrupted log drew (for tests and logs).
struct CorruptionDraw {
  TimeNs offset_ns = 0;
  Eigen::Vector3d initial_bias_dps = Eigen::Vector3d::Zero();
};

// The gyro of `gyro` as the corrupted sensor measures it. `stream` picks an independent draw
// (e.g. one per recording): the result is a function of (c, stream, gyro) only.
std::vector<GyroSample> corrupt_gyro(std::span<const GyroSample> gyro, const GyroCorruption& c,
                                     std::uint64_t stream, CorruptionDraw* draw = nullptr);

// Rates that integrate_gyro turns back into `track`'s samples (to rounding), starting from them:
// sample i's rate is the rotation from sample i−1 to i over its interval; sample 0's is 0.
std::vector<GyroSample> rates_of(const OrientationTrack& track);

// The measured orientation of a camera whose true orientation is `truth`: corrupt_gyro of its
// rates, integrated from truth's first pose.
OrientationTrack corrupted_track(const OrientationTrack& truth, const GyroCorruption& c,
                                 std::uint64_t stream, CorruptionDraw* draw = nullptr);

// The camera the viewer sees when a frame formed at the true pose `truth` is warped for the
// virtual pose `virtual_pose` with the pose its gyro measured, `measured`: dvs_run's warp
// K·R(V)·R(M)⁻¹·K⁻¹ takes the pixel K·R(T)·d of a world direction d to K·R(V)·R(M)⁻¹·R(T)·d, the
// view of E = V ⊗ M* ⊗ T (world→camera, R(p⊗q) = R(p)R(q)). E = V when M = T.
Quat viewed_camera(const Quat& virtual_pose, const Quat& measured, const Quat& truth);

// A stable 64-bit stream id for a name (FNV-1a), for callers that key draws by recording name.
std::uint64_t stream_of(const std::string& name);

// Sets every sequence's `measured` track (stream = its index) and returns each one's draw.
std::vector<CorruptionDraw> corrupt_measured_tracks(std::vector<TrainSequence>& data,
                                                    const GyroCorruption& c);

}  // namespace dvs::core::training
