#include "dvs/core/motion/pose_queue.hpp"

#include "dvs/core/geometry/quat_interpolation.hpp"

namespace dvs::core {

PoseLookup PoseQueue::at(TimeNs t) const {
  if (ring_.empty()) {
    return {Quat::identity(), LookupStatus::kEmpty};
  }
  if (t < ring_.front().t_ns) {
    return {ring_.front().q, LookupStatus::kClampedBefore};
  }
  if (t > ring_.back().t_ns) {
    return {ring_.back().q, LookupStatus::kClampedAfter};
  }
  const auto k = static_cast<std::size_t>(ring_.floor_index(t));
  const TimedQuat& a = ring_[k];
  if (a.t_ns == t || k + 1 == ring_.size()) {
    return {a.q, LookupStatus::kInside};
  }
  const TimedQuat& b = ring_[k + 1];
  const double u = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  const Quat q = method_ == InterpolationMethod::kSlerp ? slerp(a.q, b.q, u) : nlerp(a.q, b.q, u);
  return {q, LookupStatus::kInside};
}

const TimedQuat& GyroPoseQueue::append(const GyroSample& sample) {
  // Integrate on a copy first so that a rejected sample leaves both integrator and queue as
  // they were.
  GyroIntegrator next = integrator_;
  const TimedQuat pose = next.push(sample);
  poses_.push(pose);
  integrator_ = next;
  return poses_.back();
}

OisLookup OisQueue::at(TimeNs t) const {
  if (ring_.empty()) {
    return {};
  }
  if (t < ring_.front().t_ns) {
    return {ring_.front().ox, ring_.front().oy, LookupStatus::kClampedBefore};
  }
  if (t > ring_.back().t_ns) {
    return {ring_.back().ox, ring_.back().oy, LookupStatus::kClampedAfter};
  }
  const auto k = static_cast<std::size_t>(ring_.floor_index(t));
  const OisSample& a = ring_[k];
  if (a.t_ns == t || k + 1 == ring_.size()) {
    return {a.ox, a.oy, LookupStatus::kInside};
  }
  const OisSample& b = ring_[k + 1];
  const double u = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return {a.ox + u * (b.ox - a.ox), a.oy + u * (b.oy - a.oy), LookupStatus::kInside};
}

}  // namespace dvs::core
