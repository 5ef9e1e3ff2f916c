#pragma once

#include <cstddef>

#include "dvs/core/motion/gyro_integration.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/motion/pose_lookup.hpp"
#include "dvs/core/motion/timed_ring.hpp"

namespace dvs::core {

// Bounded queue of timed orientations for online use: real poses (fed from gyro samples) or the
// virtual poses the network produced. Lookups interpolate like OrientationTrack and clamp (with
// status) outside the queue. Capacity is fixed at construction; see OverflowPolicy for what a
// push into a full queue does. Call evict_before(oldest time still needed) as the stream moves.
class PoseQueue final : public PoseSource {
 public:
  explicit PoseQueue(std::size_t capacity, OverflowPolicy policy = OverflowPolicy::kDropOldest,
                     InterpolationMethod method = InterpolationMethod::kSlerp)
      : ring_(capacity, policy), method_(method) {}

  void push(const TimedQuat& pose) { ring_.push(pose); }
  PoseLookup at(TimeNs t) const override;
  void evict_before(TimeNs t) { ring_.evict_before(t); }
  void clear() { ring_.clear(); }

  const TimedRing<TimedQuat>& ring() const { return ring_; }
  std::size_t size() const { return ring_.size(); }
  bool empty() const { return ring_.empty(); }
  const TimedQuat& front() const { return ring_.front(); }
  const TimedQuat& back() const { return ring_.back(); }

 private:
  TimedRing<TimedQuat> ring_;
  InterpolationMethod method_;
};

// Real-pose queue fed incrementally with gyro samples: integrates each (gyro_integration.hpp
// convention) and keeps the result. Integration state survives eviction and overflow, so the
// orientation stays continuous however much history is dropped.
class GyroPoseQueue final : public PoseSource {
 public:
  explicit GyroPoseQueue(std::size_t capacity, OverflowPolicy policy = OverflowPolicy::kDropOldest,
                         InterpolationMethod method = InterpolationMethod::kSlerp,
                         const Quat& initial = Quat::identity())
      : integrator_(initial), poses_(capacity, policy, method) {}

  // Throws std::invalid_argument on non-increasing time or non-finite ω (queue unchanged).
  const TimedQuat& append(const GyroSample& sample);
  PoseLookup at(TimeNs t) const override { return poses_.at(t); }
  void evict_before(TimeNs t) { poses_.evict_before(t); }

  const PoseQueue& poses() const { return poses_; }
  // Newest gyro time seen, i.e. how far the real poses reach (undefined when empty()).
  TimeNs latest_time() const { return poses_.back().t_ns; }
  bool empty() const { return poses_.empty(); }

 private:
  GyroIntegrator integrator_;
  PoseQueue poses_;
};

// Bounded OIS queue with linear interpolation (same clamping/status rules as ois_at).
class OisQueue {
 public:
  explicit OisQueue(std::size_t capacity, OverflowPolicy policy = OverflowPolicy::kDropOldest)
      : ring_(capacity, policy) {}
  void push(const OisSample& sample) { ring_.push(sample); }
  OisLookup at(TimeNs t) const;
  void evict_before(TimeNs t) { ring_.evict_before(t); }
  const TimedRing<OisSample>& ring() const { return ring_; }

 private:
  TimedRing<OisSample> ring_;
};

}  // namespace dvs::core
