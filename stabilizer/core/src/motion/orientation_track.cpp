#include "dvs/core/motion/orientation_track.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "dvs/core/geometry/quat_interpolation.hpp"
#include "dvs/core/motion/gyro_integration.hpp"

namespace dvs::core {

const char* to_string(LookupStatus status) {
  switch (status) {
    case LookupStatus::kInside:
      return "inside";
    case LookupStatus::kClampedBefore:
      return "clamped before the first sample";
    case LookupStatus::kClampedAfter:
      return "clamped after the last sample";
    case LookupStatus::kEmpty:
      return "no data";
  }
  return "?";
}

PoseLookup orientation_at(std::span<const TimedQuat> samples, TimeNs t,
                          InterpolationMethod method) {
  if (samples.empty()) {
    return {Quat::identity(), LookupStatus::kEmpty};
  }
  if (t < samples.front().t_ns) {
    return {samples.front().q, LookupStatus::kClampedBefore};
  }
  if (t > samples.back().t_ns) {
    return {samples.back().q, LookupStatus::kClampedAfter};
  }
  const auto it = std::upper_bound(samples.begin(), samples.end(), t,
                                   [](TimeNs v, const TimedQuat& s) { return v < s.t_ns; });
  // samples[k-1].t <= t < samples[k].t, or t == last.
  if (it == samples.end()) {
    return {samples.back().q, LookupStatus::kInside};
  }
  const TimedQuat& b = *it;
  const TimedQuat& a = *(it - 1);
  if (t == a.t_ns) {
    return {a.q, LookupStatus::kInside};
  }
  const double u = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  const Quat q = method == InterpolationMethod::kSlerp ? slerp(a.q, b.q, u) : nlerp(a.q, b.q, u);
  return {q, LookupStatus::kInside};
}

OrientationTrack::OrientationTrack(std::vector<TimedQuat> samples, InterpolationMethod method)
    : samples_(std::move(samples)), method_(method) {
  for (std::size_t i = 1; i < samples_.size(); ++i) {
    if (samples_[i].t_ns <= samples_[i - 1].t_ns) {
      throw std::invalid_argument("OrientationTrack: sample " + std::to_string(i) + " at " +
                                  std::to_string(samples_[i].t_ns) + " ns does not increase past " +
                                  std::to_string(samples_[i - 1].t_ns) + " ns");
    }
  }
}

OrientationTrack OrientationTrack::from_gyro(std::span<const GyroSample> gyro,
                                             InterpolationMethod method) {
  return OrientationTrack(integrate_gyro(gyro), method);
}

PoseLookup OrientationTrack::relative(TimeNs t_from, TimeNs t_to) const {
  const PoseLookup from = at(t_from);
  const PoseLookup to = at(t_to);
  const LookupStatus status = from.status != LookupStatus::kInside ? from.status : to.status;
  return {normalized(to.q * conjugate(from.q)), status};
}

OisLookup ois_at(std::span<const OisSample> samples, TimeNs t) {
  if (samples.empty()) {
    return {};
  }
  if (t < samples.front().t_ns) {
    return {samples.front().ox, samples.front().oy, LookupStatus::kClampedBefore};
  }
  if (t > samples.back().t_ns) {
    return {samples.back().ox, samples.back().oy, LookupStatus::kClampedAfter};
  }
  const auto it = std::upper_bound(samples.begin(), samples.end(), t,
                                   [](TimeNs v, const OisSample& s) { return v < s.t_ns; });
  if (it == samples.end()) {
    return {samples.back().ox, samples.back().oy, LookupStatus::kInside};
  }
  const OisSample& b = *it;
  const OisSample& a = *(it - 1);
  const double u = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return {a.ox + u * (b.ox - a.ox), a.oy + u * (b.oy - a.oy), LookupStatus::kInside};
}

}  // namespace dvs::core
