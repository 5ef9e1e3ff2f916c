#include "dvs/core/training/trainer.hpp"

#include <cmath>
#include <cstring>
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

UpdateStats Trainer::run(std::span<const ClipRef> batch, int stage, std::uint64_t update_index,
                         bool train, bool augment) {
  if (batch.empty()) {
    throw std::invalid_argument("Trainer: empty batch");
  }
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
  const model::ModelOptions& mo = options_.model;
  const HistoryParams& hist = mo.history;
  const int length = options_.clip_length;
  const engine::nn::NetworkConfig& cfg = net_->config();
  const std::size_t nfeat = model::pose_feature_count(hist);
  const std::size_t flow_floats = static_cast<std::size_t>(cfg.in_channels) * cfg.in_h * cfg.in_w;
  const double scale = 1.0 / (static_cast<double>(batch.size()) * length);
  for (const ClipRef& c : batch) {
    if (c.sequence < 0 || static_cast<std::size_t>(c.sequence) >= data_->size() || c.start < 1 ||
        static_cast<std::size_t>(c.start + length) > (*data_)[c.sequence].frame_times.size()) {
      throw std::invalid_argument("Trainer: clip (" + std::to_string(c.sequence) + ", " +
                                  std::to_string(c.start) + ") is outside the data");
    }
  }

  // Workers start from the master's weights.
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

  auto rollout = [&](Worker& w, std::size_t first, std::size_t count) {
    if (count == 0) {
      return;
    }
    const int n = static_cast<int>(count);
    Tape& tape = w.tape;
    tape.clear();
    engine::nn::Network::State state = w.net.zero_state(tape, n);
    std::vector<PoseQueue> queues;
    std::vector<Quat> prev_frame_virtual(count);
    // The track each clip's network and virtual poses live on: the real one, or the measured
    // (corrupted) one; see "Gyro corruption" below.
    std::vector<const OrientationTrack*> sensed(count);
    for (std::size_t i = 0; i < count; ++i) {
      const ClipRef& c = batch[first + i];
      const TrainSequence& seq = (*data_)[static_cast<std::size_t>(c.sequence)];
      const bool corrupt =
          augment && !seq.measured.empty() && options_.measured_probability > 0.0 &&
          on_measured(options_.seed, update_index, first + i, options_.measured_probability);
      sensed[i] = corrupt ? &seq.measured : &seq.real;
      const OrientationTrack& meas = *sensed[i];
      const Quat p =
          augment ? perturbation(options_.seed, update_index, first + i, options_.perturb_deg)
                  : Quat::identity();
      const TimeNs t0 = seq.frame_times[static_cast<std::size_t>(c.start)];
      queues.emplace_back(static_cast<std::size_t>(hist.past_virtual) + 8);
      for (int j = hist.past_virtual; j >= 1; --j) {
        const TimeNs t = t0 - j * hist.step_ns;
        queues.back().push({t, normalized(p * meas.at(t).q)});
      }
      prev_frame_virtual[i] =
          normalized(p * meas.at(seq.frame_times[static_cast<std::size_t>(c.start) - 1]).q);
    }
    std::vector<float> true_real(hist.real_floats());
    std::vector<float> feats(count * nfeat);
    losses::StepPoses poses;
    poses.past = hist.past_real;
    poses.real.resize(hist.real_count());
    for (int s = 0; s < length; ++s) {
      for (std::size_t i = 0; i < count; ++i) {
        const ClipRef& c = batch[first + i];
        const TrainSequence& seq = (*data_)[static_cast<std::size_t>(c.sequence)];
        const TimeNs t = seq.frame_times[static_cast<std::size_t>(c.start + s)];
        model::pose_features(*sensed[i], queues[i], t, hist,
                             std::span<float>(feats).subspan(i * nfeat, nfeat));
      }
      const Var pose_var = tape.make(Shape::nc(n, static_cast<int>(nfeat)), false);
      std::memcpy(tape.mutable_data(pose_var), feats.data(), sizeof(float) * feats.size());
      Var flow_var;
      if (mo.use_flow) {
        flow_var = tape.make_zeroed(Shape::nchw(n, cfg.in_channels, cfg.in_h, cfg.in_w), false);
        float* dst = tape.mutable_data(flow_var);
        for (std::size_t i = 0; i < count; ++i) {
          const ClipRef& c = batch[first + i];
          const TrainSequence& seq = (*data_)[static_cast<std::size_t>(c.sequence)];
          const std::size_t k = static_cast<std::size_t>(c.start + s);
          if (seq.has_flow(k)) {
            if (seq.flows[k].size() != flow_floats) {
              throw std::invalid_argument(
                  "Trainer: " + seq.name + " has a flow of " + std::to_string(seq.flows[k].size()) +
                  " floats, the network takes " + std::to_string(flow_floats));
            }
            const std::vector<float>& input =
                mo.flow_input == model::FlowInputKind::kResidual
                    ? residual_flows_[static_cast<std::size_t>(c.sequence)]
                                     [sensed[i] == &seq.real ? 0 : 1][k]
                    : seq.flows[k];
            std::memcpy(dst + i * flow_floats, input.data(), sizeof(float) * flow_floats);
          }
        }
      }
      const Var out = model::model_step(w.net, tape, mo.use_flow, flow_var, pose_var, state);
      const float* dq_out = tape.data(out);
      float* seed = train ? tape.grad(out) : nullptr;
      for (std::size_t i = 0; i < count; ++i) {
        const ClipRef& c = batch[first + i];
        const TrainSequence& seq = (*data_)[static_cast<std::size_t>(c.sequence)];
        const std::size_t k = static_cast<std::size_t>(c.start + s);
        const TimeNs t = seq.frame_times[k];
        const float* f = feats.data() + i * nfeat;
        const Q4 dq = q4_at(dq_out + 4 * i);
        // The pose Δq applies to (ModelOptions::base): V(T − Δ), carried by the Gaussian base's
        // step when there is one.
        const Quat prev = virtual_pose_at(queues[i], *sensed[i], t - hist.step_ns).q;
        const Quat base = model::step_base_pose(mo, *sensed[i], t, prev);
        const bool flow_here = seq.has_flow(k) && weights.flow != 0.0;
        losses::FlowPair pair;
        Q4 dq_loss = dq;        // the rotation step the losses judge
        Q4 step = kIdentityQ4;  // dq_loss = dq ⊗ step
        const bool corrupt = sensed[i] != &seq.real;
        if (!corrupt) {
          for (std::size_t j = 0; j < hist.real_count(); ++j) {
            poses.real[j] = q4_at(f + 4 * j);
          }
          const float* fv = f + hist.real_floats();
          // With a single past virtual pose, C2 compares against v₋₁ ⊗ v₋₁* = identity.
          poses.v_prev2 = q4_at(fv + 4 * (hist.past_virtual >= 2 ? hist.past_virtual - 2 : 0));
          poses.v_prev1 = q4_at(fv + 4 * (hist.past_virtual - 1));
          const Quat anchor_conj = conjugate(history_anchor(seq.real, t, hist).q);
          if (flow_here) {
            pair.v_prev_frame = to_q4(prev_frame_virtual[i] * anchor_conj);
            pair.r_prev_frame = to_q4(seq.real.at(seq.frame_times[k - 1]).q * anchor_conj);
          }
          if (mo.base) {
            // V_k = Δq ⊗ P = (Δq ⊗ G) ⊗ V(T − Δ) with G = P ⊗ V(T − Δ)*, P the carried pose: the
            // losses, written for a step from v₋₁, take the effective step Δq ⊗ G, as with gyro
            // corruption below.
            const Quat g = normalized(base * conjugate(prev));
            step = {g.x, g.y, g.z, g.w};
            dq_loss = losses::qmul(dq, step);
          }
        } else {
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
          const OrientationTrack& meas = *sensed[i];
          real_history_features(seq.real, t, hist, true_real);
          for (std::size_t j = 0; j < hist.real_count(); ++j) {
            poses.real[j] = q4_at(true_real.data() + 4 * j);
          }
          const Quat anchor_conj = conjugate(history_anchor(seq.real, t, hist).q);
          const auto seen = [&](const Quat& v, TimeNs at) {
            return viewed_camera(v, meas.at(at).q, seq.real.at(at).q);
          };
          const TimeNs t1 = t - hist.step_ns, t2 = t - 2 * hist.step_ns;
          const Quat v1 = virtual_pose_at(queues[i], meas, t1).q;
          const Quat e1 = seen(v1, t1);
          const Quat e2 =
              hist.past_virtual >= 2 ? seen(virtual_pose_at(queues[i], meas, t2).q, t2) : e1;
          poses.v_prev1 = to_q4(e1 * anchor_conj);
          poses.v_prev2 = to_q4(e2 * anchor_conj);
          // With a Gaussian base, E_k = Δq ⊗ P ⊗ M_k* ⊗ T_k: the carried pose P takes V(T − Δ)'s
          // place in G.
          const Quat g = normalized((mo.base ? base : v1) * conjugate(meas.at(t).q) *
                                    seq.real.at(t).q * conjugate(e1));
          step = {g.x, g.y, g.z, g.w};
          dq_loss = losses::qmul(dq, step);
          if (flow_here) {
            const TimeNs tp = seq.frame_times[k - 1];
            pair.v_prev_frame = to_q4(seen(prev_frame_virtual[i], tp) * anchor_conj);
            pair.r_prev_frame = to_q4(seq.real.at(tp).q * anchor_conj);
          }
        }
        if (flow_here) {
          pair.flow = seq.flows[k].data();
          pair.w = seq.flow_w;
          pair.h = seq.flow_h;
        }
        const losses::StepLoss sl = losses::step_loss(
            dq_loss, poses, seq.camera, weights, flow_here ? &pair : nullptr, options_.protrusion);
        for (int term = 0; term < losses::kLossTerms; ++term) {
          w.stats.terms[static_cast<std::size_t>(term)] += sl.terms[static_cast<std::size_t>(term)];
        }
        w.stats.total += sl.total;
        ++w.stats.steps;
        if (seed != nullptr) {
          Q4 grad = sl.grad;
          if (corrupt || mo.base) {
            Q4 g_dq{}, g_step{};
            losses::qmul_backward(dq, step, sl.grad, &g_dq, &g_step);
            grad = g_dq;
          }
          for (int j = 0; j < 4; ++j) {
            seed[4 * i + j] += static_cast<float>(scale * grad[static_cast<std::size_t>(j)]);
          }
        }
        // Output step and detached feedback: V_k = Δq ⊗ q_v(T − Δ) (or Δq ⊗ P) joins the queue
        // at T.
        const Quat v = apply_network_output(Quat{dq[0], dq[1], dq[2], dq[3]}, base);
        queues[i].push({t, v});
        prev_frame_virtual[i] = v;
      }
    }
    if (train) {
      tape.backward();
    }
  };

  // Contiguous parts of the batch, one per worker.
  const std::size_t parts = std::min(workers_.size(), batch.size());
  std::vector<std::thread> threads;
  std::vector<std::exception_ptr> errors(parts);
  for (std::size_t t = 0; t < parts; ++t) {
    const std::size_t first = batch.size() * t / parts;
    const std::size_t count = batch.size() * (t + 1) / parts - first;
    auto job = [&, t, first, count] {
      try {
        rollout(*workers_[t], first, count);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    };
    if (t + 1 == parts) {
      job();
    } else {
      threads.emplace_back(job);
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

  if (train) {
    // Fixed-order sum of the workers' gradients into the master.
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
      total.grad_norm = engine::optim::clip_grad_norm(master, options_.clip_grad_norm);
    } else {
      total.grad_norm = engine::optim::clip_grad_norm(master, 1e300);
    }
    adam_->step();
  }
  return total;
}

}  // namespace dvs::core::training
