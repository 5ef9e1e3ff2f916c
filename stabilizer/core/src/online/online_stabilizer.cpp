#include "dvs/core/online/online_stabilizer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dvs/core/fixed/fixed_convert.hpp"
#include "dvs/core/smoothing/baselines.hpp"
#include "dvs/core/smoothing/crop_limit.hpp"

namespace dvs::core::online {

namespace {
constexpr TimeNs kMaxReadoutNs = 1'000'000'000;
// The horizon lock looks at the real poses of the look-ahead at this spacing.
constexpr TimeNs kHorizonLookStepNs = 40'000'000;

RollingShutterWarp make_warp(const OnlineOptions& o) {
  if (!o.lens) {
    return RollingShutterWarp(o.intrinsics, o.mesh);
  }
  const Intrinsics& a = o.lens->intrinsics();
  const Intrinsics& b = o.intrinsics;
  if (a.width != b.width || a.height != b.height || a.fx != b.fx || a.fy != b.fy || a.cx != b.cx ||
      a.cy != b.cy) {
    throw std::invalid_argument("OnlineStabilizer: the lens model's intrinsics (" +
                                o.lens->describe() + ") differ from the frame's");
  }
  return RollingShutterWarp(*o.lens, o.mesh, o.lens_output);
}
}  // namespace

double crop_margin_angle(const Intrinsics& k, double zoom) {
  return smoothing::pinhole_crop_margin(k, zoom);
}

double crop_margin_angle(const LensModel& input, const LensModel& output) {
  const Intrinsics& k = input.intrinsics();
  const std::array<Eigen::Vector2d, 4> edges = {
      Eigen::Vector2d(0.0, k.cy), Eigen::Vector2d(k.width, k.cy), Eigen::Vector2d(k.cx, 0.0),
      Eigen::Vector2d(k.cx, k.height)};
  const auto off_axis = [](const Eigen::Vector3d& ray) {
    return std::atan2(std::hypot(ray.x(), ray.y()), ray.z());
  };
  double margin = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& edge : edges) {
    const Unprojection in = input.unproject(edge);
    const Unprojection out = output.unproject(edge);
    if (!in.converged || !out.converged) {
      return 0.0;  // an edge outside a lens's field: no margin can be trusted
    }
    margin = std::min(margin, off_axis(in.ray) - off_axis(out.ray));
  }
  return std::max(0.0, margin);
}

smoothing::CropLimit crop_limit(const OnlineOptions& o) {
  if (o.max_deviation_rad >= 0.0) {
    return smoothing::CropLimit::cone(o.max_deviation_rad);
  }
  if (!o.lens || o.lens->is_pinhole()) {
    return smoothing::CropLimit::pinhole_window(o.intrinsics, o.mesh.zoom);
  }
  return smoothing::CropLimit::cone(crop_margin_angle(o));
}

double crop_margin_angle(const OnlineOptions& o) {
  // A pinhole's output is the same camera whichever output is asked: one formula for both.
  if (!o.lens || o.lens->is_pinhole()) {
    return crop_margin_angle(o.intrinsics, o.mesh.zoom);
  }
  const LensModel output = o.lens_output == LensOutput::kSameLens
                               ? o.lens->zoomed(o.mesh.zoom)
                               : LensModel::pinhole(o.intrinsics).zoomed(o.mesh.zoom);
  return crop_margin_angle(*o.lens, output);
}

namespace {

LookupStatus to_status(fx::FixedLookupStatus s) {
  switch (s) {
    case fx::FixedLookupStatus::kInside:
      return LookupStatus::kInside;
    case fx::FixedLookupStatus::kClampedBefore:
      return LookupStatus::kClampedBefore;
    case fx::FixedLookupStatus::kClampedAfter:
      return LookupStatus::kClampedAfter;
    case fx::FixedLookupStatus::kEmpty:
      break;
  }
  return LookupStatus::kEmpty;
}

// Looks t up in a ring through orientation_at_fixed / ois_at_fixed on the (at most) two samples
// around it, so the ring never needs to be contiguous.
template <typename T>
std::array<T, 2> neighbours(const TimedRing<T>& ring, TimeNs t, std::size_t& n) {
  std::array<T, 2> out{};
  n = 0;
  if (ring.empty()) {
    return out;
  }
  const std::ptrdiff_t i = ring.floor_index(t);
  if (i < 0) {
    out[0] = ring.front();
    n = 1;
  } else if (static_cast<std::size_t>(i) + 1 >= ring.size()) {
    out[0] = ring.back();
    n = 1;
  } else {
    out[0] = ring[static_cast<std::size_t>(i)];
    out[1] = ring[static_cast<std::size_t>(i) + 1];
    n = 2;
  }
  return out;
}

fx::FixedLookupStatus ring_status(std::size_t size, TimeNs first, TimeNs last, TimeNs t,
                                  fx::FixedLookupStatus inner) {
  if (size == 0) {
    return fx::FixedLookupStatus::kEmpty;
  }
  if (t < first) {
    return fx::FixedLookupStatus::kClampedBefore;
  }
  if (t > last) {
    return fx::FixedLookupStatus::kClampedAfter;
  }
  return inner == fx::FixedLookupStatus::kEmpty ? fx::FixedLookupStatus::kEmpty
                                                : fx::FixedLookupStatus::kInside;
}

// The real poses as the predictor sees them: the same lookups, with the span the stabilizer knows
// (the queues' own ends move as they are evicted; the log's do not).
class SpannedPoses final : public PoseSource {
 public:
  SpannedPoses(const PoseSource& poses, const DataSpan& span) : poses_(poses), span_(span) {}
  PoseLookup at(TimeNs t) const override { return poses_.at(t); }
  DataSpan span() const override { return span_; }

 private:
  const PoseSource& poses_;
  DataSpan span_;
};

}  // namespace

// Real poses of the fixed pipeline: Q2.30 integration into a bounded ring; lookups in Q2.30 with
// a double view for the predictor.
class OnlineStabilizer::FixedRealPoses final : public PoseSource {
 public:
  explicit FixedRealPoses(std::size_t capacity) : ring_(capacity) {}

  void append(const GyroSample& s) {
    bool saturated = false;
    const fx::GyroSampleQ q = fx::to_fixed(s, &saturated);
    const fx::FixedStepStatus st = integrator_.push(q);
    if (st == fx::FixedStepStatus::kNonIncreasingTime) {
      throw std::invalid_argument("OnlineStabilizer: gyro time " + std::to_string(s.t_ns) +
                                  " ns does not increase");
    }
    if (st == fx::FixedStepStatus::kStepTooLong) {
      throw std::invalid_argument("OnlineStabilizer: gyro gap before " + std::to_string(s.t_ns) +
                                  " ns is longer than the fixed pipeline's 4.3 s step");
    }
    ring_.push(integrator_.last());
  }

  fx::FixedPoseLookup at_fixed(TimeNs t) const {
    std::size_t n = 0;
    const auto nb = neighbours(ring_, t, n);
    fx::FixedPoseLookup r = fx::orientation_at_fixed(std::span(nb.data(), n), t);
    if (n > 0) {
      r.status = ring_status(ring_.size(), ring_.front().t_ns, ring_.back().t_ns, t, r.status);
    }
    return r;
  }

  PoseLookup at(TimeNs t) const override {
    const fx::FixedPoseLookup r = at_fixed(t);
    if (r.status == fx::FixedLookupStatus::kEmpty) {
      return {};
    }
    return {fx::to_double(r.q), to_status(r.status)};
  }

  void evict_before(TimeNs t) { ring_.evict_before(t); }
  const TimedRing<fx::TimedQuatQ30>& ring() const { return ring_; }

 private:
  fx::FixedGyroIntegrator integrator_;
  TimedRing<fx::TimedQuatQ30> ring_;
};

OnlineStabilizer::OnlineStabilizer(const OnlineOptions& options,
                                   std::unique_ptr<VirtualPosePredictor> predictor)
    : options_(options),
      predictor_(std::move(predictor)),
      gyro_(options.gyro_capacity),
      ois_(options.ois_capacity),
      warp_(make_warp(options)),
      ois_fixed_(options.ois_capacity) {
  if (!predictor_) {
    throw std::invalid_argument("OnlineStabilizer: no virtual-pose predictor");
  }
  if (options_.max_pending_frames < 1) {
    throw std::invalid_argument("OnlineStabilizer: max_pending_frames must be at least 1");
  }
  row_poses_.resize(static_cast<std::size_t>(options_.mesh.rows));
  if (options_.pipeline == RotationPipeline::kFixed) {
    fixed_ = std::make_unique<FixedRealPoses>(options_.gyro_capacity);
    fixed_rows_.resize(static_cast<std::size_t>(options_.mesh.rows));
    fixed_points_.resize(warp_.vertex_count());
    if (options_.lens) {
      fixed_lens_ = fx::to_fixed(*options_.lens, options_.lens_output);
    }
  }
  crop_limit_ = crop_limit(options_);
  if (options_.horizon) {
    gravity_ = std::make_unique<horizon::GravityEstimator>(options_.horizon->gravity);
    horizon_ = std::make_unique<horizon::HorizonLock>(*options_.horizon);
  }
  if (predictor_->uses_flow()) {
    zero_flow_.assign(
        static_cast<std::size_t>(4) * predictor_->flow_width() * predictor_->flow_height(), 0.0f);
  }
}

OnlineStabilizer::~OnlineStabilizer() = default;

const PoseSource& OnlineStabilizer::real_poses() const {
  if (fixed_) {
    return *fixed_;
  }
  return gyro_;
}

std::optional<TimeNs> OnlineStabilizer::gyro_until() const {
  return gyro_until_;
}

void OnlineStabilizer::check_taken(const char* stream, std::size_t size, std::size_t capacity,
                                   TimeNs second_oldest_ns) const {
  if (size < capacity || size < 2 || pending_.empty() || !ready(pending_.front())) {
    return;
  }
  const PendingFrame& f = pending_.front();
  const TimeNs needed_from =
      std::min(f.timing.centre_ns() - predictor_->history_ns(), f.timing.t_start_ns);
  if (second_oldest_ns > needed_from) {
    throw FramesNotTakenError(
        std::string("OnlineStabilizer: the ") + stream + " queue is full (" +
        std::to_string(capacity) + " samples) and frame " + std::to_string(f.index) +
        " is ready but not taken out; call pop() until it returns nothing after every push");
  }
}

void OnlineStabilizer::push_gyro(const GyroSample& sample) {
  if (sensors_ended_) {
    throw std::logic_error("OnlineStabilizer: push_gyro after end_sensors() or finish()");
  }
  if (fixed_) {
    const auto& ring = fixed_->ring();
    check_taken("gyro", ring.size(), ring.capacity(), ring.size() >= 2 ? ring[1].t_ns : 0);
  } else {
    const auto& ring = gyro_.poses().ring();
    check_taken("gyro", ring.size(), ring.capacity(), ring.size() >= 2 ? ring[1].t_ns : 0);
  }
  if (fixed_) {
    if (!sample.omega.allFinite()) {
      throw std::invalid_argument("OnlineStabilizer: non-finite gyro sample at " +
                                  std::to_string(sample.t_ns) + " ns");
    }
    fixed_->append(sample);
  } else {
    gyro_.append(sample);
  }
  if (!gyro_from_) {
    gyro_from_ = sample.t_ns;
  }
  gyro_until_ = sample.t_ns;
}

void OnlineStabilizer::push_ois(const OisSample& sample) {
  if (sensors_ended_) {
    throw std::logic_error("OnlineStabilizer: push_ois after end_sensors() or finish()");
  }
  if (!std::isfinite(sample.ox) || !std::isfinite(sample.oy)) {
    throw std::invalid_argument("OnlineStabilizer: non-finite OIS sample at " +
                                std::to_string(sample.t_ns) + " ns");
  }
  if (fixed_) {
    check_taken("OIS", ois_fixed_.size(), ois_fixed_.capacity(),
                ois_fixed_.size() >= 2 ? ois_fixed_[1].t_ns : 0);
  } else {
    const auto& ring = ois_.ring();
    check_taken("OIS", ring.size(), ring.capacity(), ring.size() >= 2 ? ring[1].t_ns : 0);
  }
  if (fixed_) {
    ois_fixed_.push(fx::to_fixed(sample));
  } else {
    ois_.push(sample);
  }
  ois_until_ = sample.t_ns;
}

void OnlineStabilizer::push_accel(const horizon::AccelSample& sample) {
  if (sensors_ended_) {
    throw std::logic_error("OnlineStabilizer: push_accel after end_sensors() or finish()");
  }
  if (!sample.a.allFinite()) {
    throw std::invalid_argument("OnlineStabilizer: non-finite accelerometer sample at " +
                                std::to_string(sample.t_ns) + " ns");
  }
  if (accel_until_ && sample.t_ns <= *accel_until_) {
    throw std::invalid_argument("OnlineStabilizer: accelerometer time " +
                                std::to_string(sample.t_ns) + " ns does not increase");
  }
  accel_until_ = sample.t_ns;
  if (!gravity_) {
    return;
  }
  if (accel_.size() >= options_.gyro_capacity) {
    accel_.pop_front();  // the gyro is far behind: the oldest samples are the least useful
  }
  accel_.push_back(sample);
}

void OnlineStabilizer::feed_gravity() {
  // Every sample the gyro already covers turns into the world frame with the pose at its time.
  const PoseSource& real = real_poses();
  while (!accel_.empty() &&
         (sensors_ended_ || (gyro_until_ && accel_.front().t_ns <= *gyro_until_))) {
    const PoseLookup q = real.at(accel_.front().t_ns);
    if (q.status != LookupStatus::kEmpty) {
      gravity_->push(accel_.front(), q.q);
    }
    accel_.pop_front();
  }
}

void OnlineStabilizer::push_frame(const FrameTiming& timing, std::span<const float> flow) {
  if (finished_) {
    throw std::logic_error("OnlineStabilizer: push_frame after finish()");
  }
  if (pending_.size() >= options_.max_pending_frames) {
    if (ready(pending_.front())) {
      throw FramesNotTakenError("OnlineStabilizer: " + std::to_string(pending_.size()) +
                                " frames wait and frame " + std::to_string(pending_.front().index) +
                                " is ready but not taken out; call pop() until it returns "
                                "nothing after every push");
    }
    throw std::length_error("OnlineStabilizer: " + std::to_string(pending_.size()) +
                            " frames already wait for their look-ahead; feed the gyro first");
  }
  if (!pending_.empty() && timing.t_start_ns <= pending_.back().timing.t_start_ns) {
    throw std::invalid_argument("OnlineStabilizer: frame start " +
                                std::to_string(timing.t_start_ns) + " ns does not increase");
  }
  if (timing.readout_ns < -kMaxReadoutNs || timing.readout_ns > kMaxReadoutNs) {
    // Negative is a bottom-to-top readout (FrameTiming); beyond a second is a units mistake.
    throw std::invalid_argument("OnlineStabilizer: readout time " +
                                std::to_string(timing.readout_ns) + " ns outside +-1 s");
  }
  if (predictor_->uses_flow() && !flow.empty() && flow.size() != zero_flow_.size()) {
    throw std::invalid_argument("OnlineStabilizer: flow input of " + std::to_string(flow.size()) +
                                " floats, the model needs " + std::to_string(zero_flow_.size()));
  }
  PendingFrame f;
  f.index = next_index_++;
  f.timing = timing;
  if (predictor_->uses_flow()) {
    f.flow.assign(flow.begin(), flow.end());
  }
  pending_.push_back(std::move(f));
}

void OnlineStabilizer::end_sensors() {
  sensors_ended_ = true;
}

void OnlineStabilizer::finish() {
  end_sensors();
  finished_ = true;
}

DataSpan OnlineStabilizer::real_span() const {
  DataSpan span;
  if (gyro_from_) {
    span.first = *gyro_from_;
  }
  if (sensors_ended_ && gyro_until_) {
    span.last = *gyro_until_;
  }
  return span;
}

bool OnlineStabilizer::ready(const PendingFrame& f) const {
  if (sensors_ended_) {
    return true;
  }
  if (!gyro_until_) {
    return false;
  }
  const TimeNs frame_end = f.timing.t_start_ns + f.timing.readout_ns;
  const TimeNs need = std::max(f.timing.centre_ns() + predictor_->lookahead_ns(), frame_end);
  if (*gyro_until_ < need) {
    return false;
  }
  return !ois_until_ || *ois_until_ >= frame_end;
}

std::optional<FrameOutput> OnlineStabilizer::pop() {
  if (pending_.empty() || !ready(pending_.front())) {
    return std::nullopt;
  }
  PendingFrame f = std::move(pending_.front());
  pending_.pop_front();
  return process(f);
}

FrameOutput OnlineStabilizer::process(PendingFrame& f) {
  FrameOutput out;
  out.index = f.index;
  out.timing = f.timing;
  const TimeNs centre = f.timing.centre_ns();
  const PoseSource& real = real_poses();
  const SpannedPoses spanned(real, real_span());
  const PoseLookup r = real.at(centre);
  out.real_pose = r.q;
  out.look_ahead_complete =
      gyro_until_ && *gyro_until_ >= centre + predictor_->lookahead_ns() && r.inside();
  // A frame without a flow (the first one) passes an empty flow: the model reads zeros, for a
  // residual model too (zeros of the raw flow would become minus the rotation's flow there).
  predictor_->set_frame_camera(options_.intrinsics, f.timing.readout_ns);
  Quat v = canonical(predictor_->predict(spanned, centre, f.flow));
  if (horizon_) {
    feed_gravity();
    std::vector<Quat> future;
    std::vector<double> future_dt;
    for (TimeNs dt = kHorizonLookStepNs; dt <= predictor_->lookahead_ns();
         dt += kHorizonLookStepNs) {
      future.push_back(real.at(centre + dt).q);
      future_dt.push_back(static_cast<double>(dt) * 1e-9);
    }
    const horizon::HorizonLockResult h =
        horizon_->apply(v, centre, r.q, future, future_dt, crop_limit_, *gravity_);
    v = h.virtual_pose;
    if (h.gravity_known) {
      out.horizon_strength = h.strength;
      out.horizon_roll_rad = h.roll_rad;
    }
  }
  v = crop_limit_.limit(v, r.q);
  out.virtual_pose = v;
  out.inverse_mesh.resize(warp_.vertex_count());
  if (fixed_) {
    mesh_fixed(f.timing, v, out);
  } else {
    mesh_float(f.timing, v, out);
  }
  evict(std::min(centre - predictor_->history_ns(), f.timing.t_start_ns));
  return out;
}

void OnlineStabilizer::mesh_float(const FrameTiming& t, const Quat& v, FrameOutput& out) {
  out.missing_lookups = sample_row_poses(gyro_, ois_, t, row_poses_);
  if (!ois_until_) {
    // No OIS stream: the empty OIS queue answers kEmpty for every row, which is not missing data.
    int missing = 0;
    const std::size_t n = row_poses_.size();
    for (std::size_t s = 0; s < n; ++s) {
      const TimeNs ts =
          n == 1 ? t.t_start_ns
                 : t.t_start_ns + static_cast<TimeNs>(std::llround(
                                      static_cast<double>(t.readout_ns) * static_cast<double>(s) /
                                      static_cast<double>(n - 1)));
      missing += gyro_.at(ts).inside() ? 0 : 1;
    }
    out.missing_lookups = missing;
  }
  warp_.set_frame(row_poses_, v);
  out.mesh_unconverged = warp_.inverse_mesh(out.inverse_mesh);
}

void OnlineStabilizer::mesh_fixed(const FrameTiming& t, const Quat& v, FrameOutput& out) {
  const std::size_t n = fixed_rows_.size();
  int missing = 0;
  for (std::size_t s = 0; s < n; ++s) {
    // Row times in integers: t0 + rs·s/(N−1), rounded.
    const TimeNs ts = n == 1 ? t.t_start_ns
                             : t.t_start_ns + (t.readout_ns * static_cast<TimeNs>(s) +
                                               static_cast<TimeNs>(n - 1) / 2) /
                                                  static_cast<TimeNs>(n - 1);
    const fx::FixedPoseLookup p = fixed_->at_fixed(ts);
    missing += p.status == fx::FixedLookupStatus::kInside ? 0 : 1;
    fx::FixedRowPose row;
    row.q = p.q;
    if (ois_until_) {
      std::size_t k = 0;
      const auto nb = neighbours(ois_fixed_, ts, k);
      const fx::FixedOisLookup o = fx::ois_at_fixed(std::span(nb.data(), k), ts);
      row.ox = o.ox;
      row.oy = o.oy;
      const bool inside = k > 0 && ts >= ois_fixed_.front().t_ns && ts <= ois_fixed_.back().t_ns;
      missing += inside ? 0 : 1;
    }
    fixed_rows_[s] = row;
  }
  out.missing_lookups = missing;
  const fx::FixedIntrinsics k = fx::to_fixed(options_.intrinsics);
  const fx::FixedMeshParams mp = fx::to_fixed(options_.mesh);
  const fx::FixedMeshReport rep =
      fx::fixed_inverse_mesh(k, mp, fixed_lens_, fixed_rows_, fx::to_fixed(v), fixed_points_);
  if (rep.error != fx::FixedMeshError::kOk) {
    throw std::invalid_argument("OnlineStabilizer: the fixed-point mesh refused its parameters");
  }
  // As the float mesh counts them: a vertex the lens cannot image is not converged.
  out.mesh_unconverged = rep.unconverged + rep.outside_lens;
  for (std::size_t i = 0; i < fixed_points_.size(); ++i) {
    out.inverse_mesh[i] = fx::to_double(fixed_points_[i]);
  }
}

void OnlineStabilizer::evict(TimeNs keep_from) {
  // Later frames start and are centred later than this one: nothing before keep_from is read.
  if (fixed_) {
    fixed_->evict_before(keep_from);
    ois_fixed_.evict_before(keep_from);
  } else {
    gyro_.evict_before(keep_from);
    ois_.evict_before(keep_from);
  }
}

}  // namespace dvs::core::online
