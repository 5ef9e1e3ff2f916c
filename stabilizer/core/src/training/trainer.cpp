#include "dvs/core/training/trainer.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

#include "dvs/engine/nn/init.hpp"

namespace dvs::core::training {
namespace {

using engine::Shape;
using engine::Tape;
using engine::Var;
using losses::Q4;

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
  net_->init(options_.seed);
  for (int t = 0; t < options_.threads; ++t) {
    workers_.push_back(std::make_unique<Worker>(config));
  }
  adam_ = std::make_unique<ResumableAdam>(net_->parameters(), options_.adam);
}

Trainer::~Trainer() = default;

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
    for (std::size_t i = 0; i < count; ++i) {
      const ClipRef& c = batch[first + i];
      const TrainSequence& seq = (*data_)[static_cast<std::size_t>(c.sequence)];
      const Quat p =
          augment ? perturbation(options_.seed, update_index, first + i, options_.perturb_deg)
                  : Quat::identity();
      const TimeNs t0 = seq.frame_times[static_cast<std::size_t>(c.start)];
      queues.emplace_back(static_cast<std::size_t>(hist.past_virtual) + 8);
      for (int j = hist.past_virtual; j >= 1; --j) {
        const TimeNs t = t0 - j * hist.step_ns;
        queues.back().push({t, normalized(p * seq.real.at(t).q)});
      }
      prev_frame_virtual[i] =
          normalized(p * seq.real.at(seq.frame_times[static_cast<std::size_t>(c.start) - 1]).q);
    }
    std::vector<float> feats(count * nfeat);
    losses::StepPoses poses;
    poses.past = hist.past_real;
    poses.real.resize(hist.real_count());
    for (int s = 0; s < length; ++s) {
      for (std::size_t i = 0; i < count; ++i) {
        const ClipRef& c = batch[first + i];
        const TrainSequence& seq = (*data_)[static_cast<std::size_t>(c.sequence)];
        const TimeNs t = seq.frame_times[static_cast<std::size_t>(c.start + s)];
        model::pose_features(seq.real, queues[i], t, hist,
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
            std::memcpy(dst + i * flow_floats, seq.flows[k].data(), sizeof(float) * flow_floats);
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
        for (std::size_t j = 0; j < hist.real_count(); ++j) {
          poses.real[j] = q4_at(f + 4 * j);
        }
        const float* fv = f + hist.real_floats();
        // With a single past virtual pose, C2 compares against v₋₁ ⊗ v₋₁* = identity.
        poses.v_prev2 = q4_at(fv + 4 * (hist.past_virtual >= 2 ? hist.past_virtual - 2 : 0));
        poses.v_prev1 = q4_at(fv + 4 * (hist.past_virtual - 1));
        const Q4 dq = q4_at(dq_out + 4 * i);
        const Quat anchor_conj = conjugate(history_anchor(seq.real, t, hist).q);
        losses::FlowPair pair;
        const bool flow_here = seq.has_flow(k) && weights.flow != 0.0;
        if (flow_here) {
          pair.flow = seq.flows[k].data();
          pair.w = seq.flow_w;
          pair.h = seq.flow_h;
          pair.v_prev_frame = to_q4(prev_frame_virtual[i] * anchor_conj);
          pair.r_prev_frame = to_q4(seq.real.at(seq.frame_times[k - 1]).q * anchor_conj);
        }
        const losses::StepLoss sl = losses::step_loss(
            dq, poses, seq.camera, weights, flow_here ? &pair : nullptr, options_.protrusion);
        for (int term = 0; term < losses::kLossTerms; ++term) {
          w.stats.terms[static_cast<std::size_t>(term)] += sl.terms[static_cast<std::size_t>(term)];
        }
        w.stats.total += sl.total;
        ++w.stats.steps;
        if (seed != nullptr) {
          for (int j = 0; j < 4; ++j) {
            seed[4 * i + j] += static_cast<float>(scale * sl.grad[static_cast<std::size_t>(j)]);
          }
        }
        // Output step and detached feedback: V_k = Δq ⊗ q_v(T − Δ) joins the queue at T.
        const Quat prev = virtual_pose_at(queues[i], seq.real, t - hist.step_ns).q;
        const Quat v = apply_network_output(Quat{dq[0], dq[1], dq[2], dq[3]}, prev);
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
      float* g = master[i]->grad.data();
      const std::size_t count = static_cast<std::size_t>(master[i]->grad.numel());
      std::memset(g, 0, sizeof(float) * count);
      for (std::size_t t = 0; t < parts; ++t) {
        const float* wg = workers_[t]->net.parameters()[i]->grad.data();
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
