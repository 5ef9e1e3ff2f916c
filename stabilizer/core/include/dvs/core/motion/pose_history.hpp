#pragma once

#include <cstddef>
#include <span>

#include "dvs/core/motion/pose_lookup.hpp"

namespace dvs::core {

// Shape of the network's pose input, docs/architecture.md §4.5 (defaults: the reference
// implementation).
struct HistoryParams {
  TimeNs step_ns = 40'000'000;  // Δ
  int past_real = 10;           // real poses at T − jΔ, j = 1..past_real
  int future_real = 10;         // real poses at T + jΔ, j = 1..future_real
  int past_virtual = 2;         // virtual poses at T − jΔ, j = 1..past_virtual

  std::size_t real_count() const { return static_cast<std::size_t>(past_real + 1 + future_real); }
  std::size_t real_floats() const { return 4 * real_count(); }  // 84 by default
  std::size_t virtual_floats() const { return 4 * static_cast<std::size_t>(past_virtual); }  // 8
  void validate() const;  // throws std::invalid_argument on Δ <= 0 or negative counts
};

// The anchor of step T: A = q_r(T − Δ).
PoseLookup history_anchor(const PoseSource& real, TimeNs t_centre, const HistoryParams& params);

// How complete a history was. Lookups outside the data are clamped (never identity), and counted.
struct HistoryStatus {
  int clamped = 0;            // poses that came from a clamped lookup (data missing at that time)
  int empty = 0;              // poses whose source had no data at all
  int virtual_from_real = 0;  // virtual poses that fell back to the real pose (queue too short)
  bool complete() const { return clamped == 0 && empty == 0; }
};

// Real-pose features: for j = −past_real … +future_real (ascending time), the relative rotation
// q_r(T + jΔ) ⊗ A*, written as (x, y, z, w) with w >= 0. out.size() must equal real_floats().
// Float layout: out[4·(j + past_real) + c], c = 0..3 for x, y, z, w.
HistoryStatus real_history_features(const PoseSource& real, TimeNs t_centre,
                                    const HistoryParams& params, std::span<float> out);

// Virtual-pose features: for j = past_virtual … 1 (ascending time, T − past_virtual·Δ first),
// q_v(T − jΔ) ⊗ A* as (x, y, z, w) with w >= 0; out.size() must equal virtual_floats().
// q_v(t) is interpolated over the virtual queue at the virtual poses' own times. While the queue
// is too short — empty, or its first pose is later than t — q_v(t) is the real pose q_r(t).
// A t after the newest virtual pose clamps to it (counted in `clamped`).
HistoryStatus virtual_history_features(const PoseSource& virtual_poses, const PoseSource& real,
                                       TimeNs t_centre, const HistoryParams& params,
                                       std::span<float> out);

// q_v(t) with the "real pose while the queue is too short" rule above.
PoseLookup virtual_pose_at(const PoseSource& virtual_poses, const PoseSource& real, TimeNs t,
                           bool* from_real = nullptr);

// Output step, docs/architecture.md §4.7.
struct OutputOptions {
  // Soft threshold on |Δq.xyz| (the reference uses 0.0006 at inference); 0 disables it.
  double soft_threshold = 0.0;
};
inline constexpr double kReferenceSoftThreshold = 0.0006;

// V_k = Δq' ⊗ q_v(T − Δ), where Δq' is the network's output normalized (identity if its norm is
// under 1e-6) and, when enabled, with its vector part shrunk in length by the threshold
// (v ← v·max(0, |v| − τ)/|v|, w kept) and normalized again.
Quat apply_network_output(const Quat& delta, const Quat& previous_virtual,
                          const OutputOptions& options = {});

}  // namespace dvs::core
