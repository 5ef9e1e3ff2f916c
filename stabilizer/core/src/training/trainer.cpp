#include "dvs/core/training/trainer.hpp"

#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

#include "dvs/core/training/gyro_corruption.hpp"
#include "dvs/engine/nn/init.hpp"

namespace dvs::core::training {
namespace {

using engine::Shape;
using engine::Tape;
using engine::Var;
using losses::Q4;
constexpr Q4 kIdentityQ4 = losses::kIdentity;

constexpr double kPi = 3.14159265358979323846;

Q4 to_q4(const Quat& q) {
  const Quat c = canonical(q);
  return {c.x, c.y, c.z, c.w};
}

Q4 q4_at(const float* f) {
  return {f[0], f[1], f[2], f[3]};
}

// A random rotation of up to max_deg, from a generator seeded by (seed, update, slot), so each
// clip's augmentation is the same whatever the thread split.
Quat perturbation(std::uint64_t seed, std::uint64_t update, std::size_t slot, double max_deg) {
  engine::nn::Rng rng(seed ^ (update * 0x9E3779B97F4A7C15ULL) ^
                      ((static_cast<std::uint64_t>(slot) + 1) * 0xD1B54A32D192ED03ULL));
  // Uniform axis on the sphere, uniform angle.
  const double z = rng.uniform(-1.0f, 1.0f);
  const double phi = rng.uniform(0.0f, static_cast<float>(2.0 * kPi));
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double angle = rng.uniform(0.0f, 1.0f) * max_deg * kPi / 180.0;
  return Quat::from_axis_angle(Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z), angle);
}

// Whether clip `slot` of this update is rolled out on its sequence's measured (corrupted) gyro:
// a draw of its own stream, so the choice does not move the perturbation's draws.
bool on_measured(std::uint64_t seed, std::uint64_t update, std::size_t slot, double probability) {
  if (probability >= 1.0) {
    return true;
  }
  engine::nn::Rng rng(seed ^ 0x5851F42D4C957F2DULL ^ (update * 0xC2B2AE3D27D4EB4FULL) ^
                      ((static_cast<std::uint64_t>(slot) + 1) * 0x165667B19E3779F9ULL));
  return rng.uniform(0.0f, 1.0f) < probability;
}

}  // namespace

struct Trainer::Worker {
  explicit Worker(const engine::nn::NetworkConfig& config) : net(config) {}
  engine::nn::Network net;
  Tape tape;
  UpdateStats stats;
};

Trainer::Trainer(const engine::nn::NetworkConfig& config, const TrainerOptions& options,
                 const std::vector<TrainSequence>* data)
    : options_(options), data_(data), net_(std::make_unique<engine::nn::Network>(config)) {
  if (data_ == nullptr) {
    throw std::invalid_argument("Trainer: no data");
  }
  if (options_.threads < 1 || options_.threads > 64) {
    throw std::invalid_argument("Trainer: threads must be 1..64");
  }
  if (options_.clip_length < 1) {
    throw std::invalid_argument("Trainer: clip length must be >= 1");
  }
  if (options_.model.history.past_virtual < 1) {
    throw std::invalid_argument("Trainer: the losses need at least one past virtual pose");
  }
  if (static_cast<std::size_t>(config.pose_features) !=
      model::pose_feature_count(options_.model.history)) {
    throw std::invalid_argument("Trainer: the network's pose_features does not match the history");
  }
  if (options_.model.use_flow && options_.model.flow_input == model::FlowInputKind::kResidual) {
    make_residual_flows(config);
  }
  net_->init(options_.seed);
  for (int t = 0; t < options_.threads; ++t) {
    workers_.push_back(std::make_unique<Worker>(config));
  }
  adam_ = std::make_unique<ResumableAdam>(net_->parameters(), options_.adam);
}

Trainer::~Trainer() = default;

void Trainer::make_residual_flows(const engine::nn::NetworkConfig& config) {
  residual_flows_.resize(data_->size());
  for (std::size_t q = 0; q < data_->size(); ++q) {
    const TrainSequence& seq = (*data_)[q];
    for (int track = 0; track < 2; ++track) {
      // From the track the network sees (the corrupted one when corrupted), as dvs_run computes
      // it from its gyro: what the measured rotation leaves unexplained.
      const OrientationTrack& sensed = track == 0 ? seq.real : seq.measured;
      if (sensed.empty()) {
        continue;
      }
      std::vector<std::vector<float>>& out = residual_flows_[q][static_cast<std::size_t>(track)];
      out.resize(seq.flows.size());
      for (std::size_t k = 1; k < seq.flows.size() && k < seq.frame_times.size(); ++k) {
        if (!seq.has_flow(k)) {
          continue;
        }
        out[k] = seq.flows[k];
        const model::FlowPairGeometry pair{seq.frame_times[k - 1], seq.frame_times[k],
                                           seq.readout_ns, seq.camera.intrinsics()};
        model::subtract_rotation_flow(sensed, pair, config.in_w, config.in_h, out[k]);
      }
    }
  }
}

UpdateStats Trainer::update(std::span<const ClipRef> batch, int stage, std::uint64_t update_index) {
  return run(batch, stage, update_index, true, true);
}

UpdateStats Trainer::evaluate(std::span<const ClipRef> batch, int stage, std::uint64_t update_index,
                              bool augment) {
  return run(batch, stage, update_index, false, augment);
}

// What one call of Trainer::run rolls out: the batch, the stage's loss weights, whether it trains
// and augments, and the gradient scale (the mean over the batch's steps).
struct Trainer::Pass {
  std::span<const ClipRef> batch;
  losses::LossWeights weights;
  std::uint64_t update_index = 0;
  bool train = false;
  bool augment = false;
  double scale = 0.0;
};

namespace {

// One clip's rollout state.
struct ClipState {
  // The track the clip's network and virtual poses live on: the real one, or the measured
  // (corrupted) one; see "Gyro corruption" in measured_track_inputs.
  const OrientationTrack* sensed = nullptr;
  PoseQueue queue;  // its virtual poses, the network's feedback
  Quat prev_frame_virtual;
};

// One clip at one step, as the losses' inputs are made from it.
struct ClipStep {
  const TrainSequence& seq;
  const ClipState& clip;
  const HistoryParams& hist;
  TimeNs t = 0;
  std::size_t k = 0;  // the frame
  Quat prev;          // V(T − Δ)
  Quat base;          // the pose Δq applies to
  bool flow_here = false;
};

// What the losses judge at one step.
struct LossInputs {
  Q4 dq_loss;             // the rotation step the losses judge
  Q4 step = kIdentityQ4;  // dq_loss = dq ⊗ step
  losses::FlowPair pair;
};

// The losses' inputs of a clip rolled out on its real track: the features are the poses.
LossInputs real_track_inputs(const ClipStep& cs, const model::ModelOptions& mo, const float* f,
                             const Q4& dq, losses::StepPoses& poses) {
  const HistoryParams& hist = cs.hist;
  LossInputs in;
  in.dq_loss = dq;
  for (std::size_t j = 0; j < hist.real_count(); ++j) {
    poses.real[j] = q4_at(f + 4 * j);
  }
  const float* fv = f + hist.real_floats();
  // With a single past virtual pose, C2 compares against v₋₁ ⊗ v₋₁* = identity.
  poses.v_prev2 = q4_at(fv + 4 * (hist.past_virtual >= 2 ? hist.past_virtual - 2 : 0));
  poses.v_prev1 = q4_at(fv + 4 * (hist.past_virtual - 1));
  const Quat anchor_conj = conjugate(history_anchor(cs.seq.real, cs.t, hist).q);
  if (cs.flow_here) {
    in.pair.v_prev_frame = to_q4(cs.clip.prev_frame_virtual * anchor_conj);
    in.pair.r_prev_frame = to_q4(cs.seq.real.at(cs.seq.frame_times[cs.k - 1]).q * anchor_conj);
  }
  if (mo.base) {
    // V_k = Δq ⊗ P = (Δq ⊗ G) ⊗ V(T − Δ) with G = P ⊗ V(T − Δ)*, P the carried pose: the
    // losses, written for a step from v₋₁, take the effective step Δq ⊗ G, as with gyro
    // corruption below.
    const Quat g = normalized(cs.base * conjugate(cs.prev));
    in.step = {g.x, g.y, g.z, g.w};
    in.dq_loss = losses::qmul(dq, in.step);
  }
  return in;
}

// The losses' inputs of a clip rolled out on its measured (corrupted) track.
//
// Gyro corruption. dvs_run warps each frame by K·R(V)·R(M)⁻¹·K⁻¹, V the virtual pose
// and M the pose its (corrupted) gyro measured, while the frame's pixels were formed
// by the true pose T: a world direction d at x = K·R(T)·d lands at
// K·R(V)·R(M)⁻¹·R(T)·d. What the viewer sees is therefore the camera
//   E = V ⊗ M* ⊗ T
// (world→camera, R(p⊗q) = R(p)R(q)), and E = V when the gyro is exact. The network
// and its virtual-pose feedback stay in the measured world (features from M, V_k =
// Δq ⊗ V(T − Δ), as dvs_run runs them); every loss judges E against the true poses:
//  - v₋₁, v₋₂ are E(T − Δ), E(T − 2Δ), with V there from the queue and M, T from the
//    tracks; the real window is T's, all relative to the true anchor T(T − Δ);
//  - E_k = Δq ⊗ V(T − Δ) ⊗ M_k* ⊗ T_k = (Δq ⊗ G) ⊗ E(T − Δ) with
//    G = V(T − Δ) ⊗ M_k* ⊗ T_k ⊗ E(T − Δ)*, so the losses, written for v = Δq ⊗ v₋₁,
//    take the effective step Δq ⊗ G (G = identity when M = T) and C1/C2 judge E's
//    steps; dL/dΔq = dL/d(Δq ⊗ G) ⊗ G* (qmul_backward);
//  - protrusion compares E with T: R(E)·R(T)⁻¹ = R(V)·R(M)⁻¹, the warp dvs_run applies,
//    so the crop-margin judgement is the physical one;
//  - the flow loss maps the true flow by E·T⁻¹ at frames k − 1 and k: again the warps
//    applied, so it asks that the displayed frames line up.
// The network can only lower these by seeing what M gets wrong, and the flow, computed
// from the true images, is what shows it.
LossInputs measured_track_inputs(const ClipStep& cs, const model::ModelOptions& mo, const Q4& dq,
                                 losses::StepPoses& poses, std::vector<float>& true_real) {
  const HistoryParams& hist = cs.hist;
  const TrainSequence& seq = cs.seq;
  const OrientationTrack& meas = *cs.clip.sensed;
  const TimeNs t = cs.t;
  LossInputs in;
  in.dq_loss = dq;
  real_history_features(seq.real, t, hist, true_real);
  for (std::size_t j = 0; j < hist.real_count(); ++j) {
    poses.real[j] = q4_at(true_real.data() + 4 * j);
  }
  const Quat anchor_conj = conjugate(history_anchor(seq.real, t, hist).q);
  const auto seen = [&](const Quat& v, TimeNs at) {
    return viewed_camera(v, meas.at(at).q, seq.real.at(at).q);
  };
  const TimeNs t1 = t - hist.step_ns, t2 = t - 2 * hist.step_ns;
  const Quat v1 = virtual_pose_at(cs.clip.queue, meas, t1).q;
  const Quat e1 = seen(v1, t1);
  const Quat e2 =
      hist.past_virtual >= 2 ? seen(virtual_pose_at(cs.clip.queue, meas, t2).q, t2) : e1;
  poses.v_prev1 = to_q4(e1 * anchor_conj);
  poses.v_prev2 = to_q4(e2 * anchor_conj);
  // With a Gaussian base, E_k = Δq ⊗ P ⊗ M_k* ⊗ T_k: the carried pose P takes V(T − Δ)'s
  // place in G.
  const Quat g = normalized((mo.base ? cs.base : v1) * conjugate(meas.at(t).q) * seq.real.at(t).q *
                            conjugate(e1));
  in.step = {g.x, g.y, g.z, g.w};
  in.dq_loss = losses::qmul(dq, in.step);
  if (cs.flow_here) {
    const TimeNs tp = seq.frame_times[cs.k - 1];
    in.pair.v_prev_frame = to_q4(seen(cs.clip.prev_frame_virtual, tp) * anchor_conj);
    in.pair.r_prev_frame = to_q4(seq.real.at(tp).q * anchor_conj);
  }
  return in;
}

void add_step_loss(UpdateStats& stats, const losses::StepLoss& sl) {
  for (int term = 0; term < losses::kLossTerms; ++term) {
    stats.terms[static_cast<std::size_t>(term)] += sl.terms[static_cast<std::size_t>(term)];
  }
  stats.total += sl.total;
  ++stats.steps;
}

// Runs job(part, first, count) over `parts` contiguous parts of `size` items, the last part on
// the calling thread, and rethrows the first part's error (in part order).
void in_parts(std::size_t size, std::size_t parts,
              const std::function<void(std::size_t, std::size_t, std::size_t)>& job) {
  std::vector<std::thread> threads;
  std::vector<std::exception_ptr> errors(parts);
  for (std::size_t t = 0; t < parts; ++t) {
    const std::size_t first = size * t / parts;
    const std::size_t count = size * (t + 1) / parts - first;
    auto part = [&, t, first, count] {
      try {
        job(t, first, count);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    };
    if (t + 1 == parts) {
      part();
    } else {
      threads.emplace_back(part);
    }
  }
  for (auto& th : threads) {
    th.join();
  }
  for (auto& e : errors) {
    if (e) {
      std::rethrow_exception(e);
    }
  }
}

}  // namespace

// One worker's contiguous part of a batch, rolled out step by step on the worker's tape.
class Trainer::Rollout {
 public:
  Rollout(const Trainer& trainer, const Pass& pass, Worker& worker, std::size_t first,
          std::size_t count)
      : tr_(trainer),
        pass_(pass),
        w_(worker),
        first_(first),
        count_(count),
        mo_(trainer.options_.model),
        hist_(mo_.history),
        cfg_(trainer.net_->config()),
        nfeat_(model::pose_feature_count(hist_)),
        flow_floats_(static_cast<std::size_t>(cfg_.in_channels) * cfg_.in_h * cfg_.in_w) {}

  void run() {
    if (count_ == 0) {
      return;
    }
    const int n = static_cast<int>(count_);
    Tape& tape = w_.tape;
    tape.clear();
    engine::nn::Network::State state = w_.net.zero_state(tape, n);
    start_clips();
    true_real_.resize(hist_.real_floats());
    feats_.resize(count_ * nfeat_);
    poses_.past = hist_.past_real;
    poses_.real.resize(hist_.real_count());
    for (int s = 0; s < tr_.options_.clip_length; ++s) {
      const Var pose_var = pose_input(s);
      Var flow_var;
      if (mo_.use_flow) {
        flow_var = flow_input(s);
      }
      const Var out = model::model_step(w_.net, tape, mo_.use_flow, flow_var, pose_var, state);
      const float* dq_out = tape.data(out);
      float* seed = pass_.train ? tape.grad(out) : nullptr;
      for (std::size_t i = 0; i < count_; ++i) {
        judge_step(i, s, dq_out, seed);
      }
    }
    if (pass_.train) {
      tape.backward();
    }
  }

 private:
  const ClipRef& clip_ref(std::size_t i) const { return pass_.batch[first_ + i]; }
  const TrainSequence& sequence(std::size_t i) const {
    return (*tr_.data_)[static_cast<std::size_t>(clip_ref(i).sequence)];
  }

  // Each clip's track, its augmentation, and its virtual-pose queue filled before its start.
  void start_clips() {
    const TrainerOptions& o = tr_.options_;
    clips_.reserve(count_);
    for (std::size_t i = 0; i < count_; ++i) {
      const ClipRef& c = clip_ref(i);
      const TrainSequence& seq = sequence(i);
      const bool corrupt =
          pass_.augment && !seq.measured.empty() && o.measured_probability > 0.0 &&
          on_measured(o.seed, pass_.update_index, first_ + i, o.measured_probability);
      const OrientationTrack& meas = corrupt ? seq.measured : seq.real;
      const Quat p = pass_.augment
                         ? perturbation(o.seed, pass_.update_index, first_ + i, o.perturb_deg)
                         : Quat::identity();
      const TimeNs t0 = seq.frame_times[static_cast<std::size_t>(c.start)];
      clips_.push_back(
          ClipState{&meas, PoseQueue(static_cast<std::size_t>(hist_.past_virtual) + 8), {}});
      ClipState& clip = clips_.back();
      for (int j = hist_.past_virtual; j >= 1; --j) {
        const TimeNs t = t0 - j * hist_.step_ns;
        clip.queue.push({t, normalized(p * meas.at(t).q)});
      }
      clip.prev_frame_virtual =
          normalized(p * meas.at(seq.frame_times[static_cast<std::size_t>(c.start) - 1]).q);
    }
  }

  // The pose features of every clip at step s, as the network's pose input.
  Var pose_input(int s) {
    for (std::size_t i = 0; i < count_; ++i) {
      const TrainSequence& seq = sequence(i);
      const TimeNs t = seq.frame_times[static_cast<std::size_t>(clip_ref(i).start + s)];
      model::pose_features(*clips_[i].sensed, clips_[i].queue, t, hist_,
                           std::span<float>(feats_).subspan(i * nfeat_, nfeat_));
    }
    Tape& tape = w_.tape;
    const Var pose_var =
        tape.make(Shape::nc(static_cast<int>(count_), static_cast<int>(nfeat_)), false);
    std::memcpy(tape.mutable_data(pose_var), feats_.data(), sizeof(float) * feats_.size());
    return pose_var;
  }

  // The flow of every clip at step s (zero where a frame has none), as the network's flow input.
  Var flow_input(int s) {
    Tape& tape = w_.tape;
    const Var flow_var = tape.make_zeroed(
        Shape::nchw(static_cast<int>(count_), cfg_.in_channels, cfg_.in_h, cfg_.in_w), false);
    float* dst = tape.mutable_data(flow_var);
    for (std::size_t i = 0; i < count_; ++i) {
      const ClipRef& c = clip_ref(i);
      const TrainSequence& seq = sequence(i);
      const std::size_t k = static_cast<std::size_t>(c.start + s);
      if (!seq.has_flow(k)) {
        continue;
      }
      if (seq.flows[k].size() != flow_floats_) {
        throw std::invalid_argument("Trainer: " + seq.name + " has a flow of " +
                                    std::to_string(seq.flows[k].size()) +
                                    " floats, the network takes " + std::to_string(flow_floats_));
      }
      const std::vector<float>& input =
          mo_.flow_input == model::FlowInputKind::kResidual
              ? tr_.residual_flows_[static_cast<std::size_t>(c.sequence)]
                                   [clips_[i].sensed == &seq.real ? 0 : 1][k]
              : seq.flows[k];
      std::memcpy(dst + i * flow_floats_, input.data(), sizeof(float) * flow_floats_);
    }
    return flow_var;
  }

  // Clip i's loss at step s, its gradient seeded on the network's output, and the output's step
  // fed back to the clip's virtual poses.
  void judge_step(std::size_t i, int s, const float* dq_out, float* seed) {
    const TrainSequence& seq = sequence(i);
    ClipState& clip = clips_[i];
    const std::size_t k = static_cast<std::size_t>(clip_ref(i).start + s);
    const TimeNs t = seq.frame_times[k];
    const Q4 dq = q4_at(dq_out + 4 * i);
    // The pose Δq applies to (ModelOptions::base): V(T − Δ), carried by the Gaussian base's
    // step when there is one.
    const Quat prev = virtual_pose_at(clip.queue, *clip.sensed, t - hist_.step_ns).q;
    const Quat base = model::step_base_pose(mo_, *clip.sensed, t, prev);
    const ClipStep cs{seq, clip, hist_, t,
                      k,   prev, base,  seq.has_flow(k) && pass_.weights.flow != 0.0};
    const bool corrupt = clip.sensed != &seq.real;
    LossInputs in = corrupt ? measured_track_inputs(cs, mo_, dq, poses_, true_real_)
                            : real_track_inputs(cs, mo_, feats_.data() + i * nfeat_, dq, poses_);
    if (cs.flow_here) {
      in.pair.flow = seq.flows[k].data();
      in.pair.w = seq.flow_w;
      in.pair.h = seq.flow_h;
    }
    const losses::StepLoss sl =
        losses::step_loss(in.dq_loss, poses_, seq.camera, pass_.weights,
                          cs.flow_here ? &in.pair : nullptr, tr_.options_.protrusion);
    add_step_loss(w_.stats, sl);
    if (seed != nullptr) {
      Q4 grad = sl.grad;
      if (corrupt || mo_.base) {
        Q4 g_dq{}, g_step{};
        losses::qmul_backward(dq, in.step, sl.grad, &g_dq, &g_step);
        grad = g_dq;
      }
      for (int j = 0; j < 4; ++j) {
        seed[4 * i + j] += static_cast<float>(pass_.scale * grad[static_cast<std::size_t>(j)]);
      }
    }
    // Output step and detached feedback: V_k = Δq ⊗ q_v(T − Δ) (or Δq ⊗ P) joins the queue
    // at T.
    const Quat v = apply_network_output(Quat{dq[0], dq[1], dq[2], dq[3]}, base);
    clip.queue.push({t, v});
    clip.prev_frame_virtual = v;
  }

  const Trainer& tr_;
  const Pass& pass_;
  Worker& w_;
  const std::size_t first_, count_;
  const model::ModelOptions& mo_;
  const HistoryParams& hist_;
  const engine::nn::NetworkConfig& cfg_;
  const std::size_t nfeat_;
  const std::size_t flow_floats_;
  std::vector<ClipState> clips_;
  std::vector<float> true_real_;
  std::vector<float> feats_;
  losses::StepPoses poses_;
};

losses::LossWeights Trainer::stage_weights(int stage) const {
  losses::LossWeights weights = losses::LossWeights::stage(stage);
  weights.c1 = options_.c1_weight;
  weights.c2 = options_.c2_weight;
  if (stage >= 2) {
    weights.centring = options_.centring_weight;
    weights.centring_sigma = options_.centring_sigma_steps;
  }
  if (stage == 3) {
    weights.flow = options_.flow_weight;
  }
  return weights;
}

void Trainer::check_clips(std::span<const ClipRef> batch) const {
  const int length = options_.clip_length;
  for (const ClipRef& c : batch) {
    if (c.sequence < 0 || static_cast<std::size_t>(c.sequence) >= data_->size() || c.start < 1 ||
        static_cast<std::size_t>(c.start + length) > (*data_)[c.sequence].frame_times.size()) {
      throw std::invalid_argument("Trainer: clip (" + std::to_string(c.sequence) + ", " +
                                  std::to_string(c.start) + ") is outside the data");
    }
  }
}

// Workers start from the master's weights.
void Trainer::start_workers(bool train) {
  std::vector<engine::Parameter*> master = net_->parameters();
  for (auto& w : workers_) {
    std::vector<engine::Parameter*> ps = w->net.parameters();
    for (std::size_t i = 0; i < ps.size(); ++i) {
      std::memcpy(ps[i]->value.data(), master[i]->value.data(),
                  sizeof(float) * static_cast<std::size_t>(master[i]->value.numel()));
      ps[i]->version = master[i]->version + 1 + ps[i]->version;
    }
    w->net.zero_grad();
    w->stats = UpdateStats{};
    w->tape.set_recording(train);
  }
}

UpdateStats Trainer::mean_stats(std::size_t parts) const {
  UpdateStats total;
  for (std::size_t t = 0; t < parts; ++t) {
    const UpdateStats& s = workers_[t]->stats;
    for (std::size_t k = 0; k < total.terms.size(); ++k) {
      total.terms[k] += s.terms[k];
    }
    total.total += s.total;
    total.steps += s.steps;
  }
  for (double& v : total.terms) {
    v /= total.steps;
  }
  total.total /= total.steps;
  return total;
}

// Fixed-order sum of the workers' gradients into the master; returns the norm before clipping.
double Trainer::gather_gradients(std::size_t parts) {
  std::vector<engine::Parameter*> master = net_->parameters();
  for (std::size_t i = 0; i < master.size(); ++i) {
    float* g = master[i]->grad().data();
    const std::size_t count = static_cast<std::size_t>(master[i]->grad().numel());
    std::memset(g, 0, sizeof(float) * count);
    for (std::size_t t = 0; t < parts; ++t) {
      const float* wg = workers_[t]->net.parameters()[i]->grad().data();
      for (std::size_t j = 0; j < count; ++j) {
        g[j] += wg[j];
      }
    }
  }
  if (options_.clip_grad_norm > 0.0) {
    return engine::optim::clip_grad_norm(master, options_.clip_grad_norm);
  }
  return engine::optim::clip_grad_norm(master, 1e300);
}

UpdateStats Trainer::run(std::span<const ClipRef> batch, int stage, std::uint64_t update_index,
                         bool train, bool augment) {
  if (batch.empty()) {
    throw std::invalid_argument("Trainer: empty batch");
  }
  const Pass pass{batch,        stage_weights(stage),
                  update_index, train,
                  augment,      1.0 / (static_cast<double>(batch.size()) * options_.clip_length)};
  check_clips(batch);
  start_workers(train);
  // Contiguous parts of the batch, one per worker.
  const std::size_t parts = std::min(workers_.size(), batch.size());
  in_parts(batch.size(), parts, [&](std::size_t t, std::size_t first, std::size_t count) {
    Rollout(*this, pass, *workers_[t], first, count).run();
  });
  UpdateStats total = mean_stats(parts);
  if (train) {
    total.grad_norm = gather_gradients(parts);
    adam_->step();
  }
  return total;
}

}  // namespace dvs::core::training
