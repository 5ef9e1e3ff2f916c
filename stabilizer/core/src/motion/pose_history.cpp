#include "dvs/core/motion/pose_history.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dvs::core {
namespace {

void count(HistoryStatus& status, LookupStatus s) {
  if (s == LookupStatus::kEmpty) {
    ++status.empty;
  } else if (s != LookupStatus::kInside) {
    ++status.clamped;
  }
}

void write(std::span<float> out, std::size_t slot, const Quat& q) {
  const Quat c = canonical(q);
  out[4 * slot + 0] = static_cast<float>(c.x);
  out[4 * slot + 1] = static_cast<float>(c.y);
  out[4 * slot + 2] = static_cast<float>(c.z);
  out[4 * slot + 3] = static_cast<float>(c.w);
}

void check_size(std::span<float> out, std::size_t expected, const char* what) {
  if (out.size() != expected) {
    throw std::invalid_argument(std::string(what) + ": output has " + std::to_string(out.size()) +
                                " floats, expected " + std::to_string(expected));
  }
}

}  // namespace

void HistoryParams::validate() const {
  if (step_ns <= 0 || past_real < 0 || future_real < 0 || past_virtual < 0) {
    throw std::invalid_argument(
        "HistoryParams: need step_ns > 0 and non-negative counts, got Δ = " +
        std::to_string(step_ns) + " ns, " + std::to_string(past_real) + "/" +
        std::to_string(future_real) + "/" + std::to_string(past_virtual));
  }
}

PoseLookup history_anchor(const PoseSource& real, TimeNs t_centre, const HistoryParams& params) {
  return real.at(t_centre - params.step_ns);
}

HistoryStatus real_history_features(const PoseSource& real, TimeNs t_centre,
                                    const HistoryParams& params, std::span<float> out) {
  params.validate();
  check_size(out, params.real_floats(), "real_history_features");
  HistoryStatus status;
  const PoseLookup anchor = history_anchor(real, t_centre, params);
  const Quat anchor_inv = conjugate(anchor.q);
  for (int j = -params.past_real; j <= params.future_real; ++j) {
    const PoseLookup p = real.at(t_centre + j * params.step_ns);
    count(status, p.status);
    write(out, static_cast<std::size_t>(j + params.past_real), p.q * anchor_inv);
  }
  return status;
}

PoseLookup virtual_pose_at(const PoseSource& virtual_poses, const PoseSource& real, TimeNs t,
                           bool* from_real) {
  const PoseLookup v = virtual_poses.at(t);
  const bool too_short =
      v.status == LookupStatus::kEmpty || v.status == LookupStatus::kClampedBefore;
  if (from_real != nullptr) {
    *from_real = too_short;
  }
  return too_short ? real.at(t) : v;
}

HistoryStatus virtual_history_features(const PoseSource& virtual_poses, const PoseSource& real,
                                       TimeNs t_centre, const HistoryParams& params,
                                       std::span<float> out) {
  params.validate();
  check_size(out, params.virtual_floats(), "virtual_history_features");
  HistoryStatus status;
  const PoseLookup anchor = history_anchor(real, t_centre, params);
  const Quat anchor_inv = conjugate(anchor.q);
  for (int j = params.past_virtual; j >= 1; --j) {
    bool from_real = false;
    const PoseLookup p =
        virtual_pose_at(virtual_poses, real, t_centre - j * params.step_ns, &from_real);
    count(status, p.status);
    status.virtual_from_real += from_real ? 1 : 0;
    write(out, static_cast<std::size_t>(params.past_virtual - j), p.q * anchor_inv);
  }
  return status;
}

Quat apply_network_output(const Quat& delta, const Quat& previous_virtual,
                          const OutputOptions& options) {
  Quat d = norm(delta) < 1e-6 ? Quat::identity() : normalized(delta);
  if (options.soft_threshold > 0.0) {
    const double v = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    const double scale = v > options.soft_threshold ? (v - options.soft_threshold) / v : 0.0;
    d = normalized({d.x * scale, d.y * scale, d.z * scale, d.w});
  }
  return normalized(d * previous_virtual);
}

}  // namespace dvs::core
