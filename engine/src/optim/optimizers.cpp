#include "dvs/engine/optim/optimizers.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dvs::engine::optim {

Adam::Adam(std::vector<Parameter*> params, const AdamOptions& options)
    : params_(std::move(params)), options_(options) {
  if (!(options.lr >= 0) || !(options.beta1 >= 0 && options.beta1 < 1) ||
      !(options.beta2 >= 0 && options.beta2 < 1) || !(options.eps > 0) ||
      !(options.weight_decay >= 0)) {
    throw std::invalid_argument("Adam: lr >= 0, betas in [0, 1), eps > 0, weight_decay >= 0");
  }
  for (Parameter* p : params_) {
    m_.emplace_back(p->value.shape());
    v_.emplace_back(p->value.shape());
  }
}

void Adam::step() {
  ++t_;
  const AdamOptions& o = options_;
  const double c1 = 1.0 - std::pow(double(o.beta1), double(t_));
  const double c2 = 1.0 - std::pow(double(o.beta2), double(t_));
  const float step_size = static_cast<float>(o.lr / c1);
  const float inv_sqrt_c2 = static_cast<float>(1.0 / std::sqrt(c2));
  for (std::size_t k = 0; k < params_.size(); ++k) {
    Parameter& p = *params_[k];
    float* w = p.value.data();
    const float* g = p.grad().data();
    float* m = m_[k].data();
    float* v = v_[k].data();
    for (std::int64_t i = 0; i < p.value.numel(); ++i) {
      float gi = g[i];
      if (o.decoupled) {
        w[i] -= o.lr * o.weight_decay * w[i];
      } else {
        gi += o.weight_decay * w[i];
      }
      m[i] = o.beta1 * m[i] + (1.0f - o.beta1) * gi;
      v[i] = o.beta2 * v[i] + (1.0f - o.beta2) * gi * gi;
      w[i] -= step_size * m[i] / (std::sqrt(v[i]) * inv_sqrt_c2 + o.eps);
    }
    ++p.version;
  }
}

AdamState Adam::state() const {
  AdamState s;
  s.steps = t_;
  for (std::size_t k = 0; k < params_.size(); ++k) {
    s.first_moment.emplace_back(m_[k].data(), m_[k].data() + m_[k].numel());
    s.second_moment.emplace_back(v_[k].data(), v_[k].data() + v_[k].numel());
  }
  return s;
}

void Adam::restore(const AdamState& s) {
  if (s.steps < 0) {
    throw std::invalid_argument("Adam::restore: negative step count " + std::to_string(s.steps));
  }
  if (s.first_moment.size() != params_.size() || s.second_moment.size() != params_.size()) {
    throw std::invalid_argument(
        "Adam::restore: the state holds " + std::to_string(s.first_moment.size()) + " first and " +
        std::to_string(s.second_moment.size()) + " second moments, the optimizer has " +
        std::to_string(params_.size()) + " parameters");
  }
  for (std::size_t k = 0; k < params_.size(); ++k) {
    const auto n = static_cast<std::size_t>(params_[k]->value.numel());
    for (const auto* moment : {&s.first_moment[k], &s.second_moment[k]}) {
      if (moment->size() != n) {
        throw std::invalid_argument(
            "Adam::restore: parameter " + std::to_string(k) + " (" + params_[k]->name + ", " +
            params_[k]->value.shape().to_string() + ") has " + std::to_string(n) +
            " weights, its " + (moment == &s.first_moment[k] ? "first" : "second") +
            " moment in the state " + std::to_string(moment->size()));
      }
    }
  }
  for (std::size_t k = 0; k < params_.size(); ++k) {
    std::copy(s.first_moment[k].begin(), s.first_moment[k].end(), m_[k].data());
    std::copy(s.second_moment[k].begin(), s.second_moment[k].end(), v_[k].data());
  }
  t_ = s.steps;
}

Sgd::Sgd(std::vector<Parameter*> params, const SgdOptions& options)
    : params_(std::move(params)), options_(options) {
  if (!(options.lr >= 0) || !(options.momentum >= 0) || !(options.weight_decay >= 0)) {
    throw std::invalid_argument("Sgd: lr, momentum and weight_decay must be >= 0");
  }
  for (Parameter* p : params_) {
    buf_.emplace_back(p->value.shape());
  }
}

void Sgd::step() {
  const SgdOptions& o = options_;
  for (std::size_t k = 0; k < params_.size(); ++k) {
    Parameter& p = *params_[k];
    float* w = p.value.data();
    const float* g = p.grad().data();
    float* b = buf_[k].data();
    for (std::int64_t i = 0; i < p.value.numel(); ++i) {
      const float gi = g[i] + o.weight_decay * w[i];
      b[i] = first_ ? gi : o.momentum * b[i] + gi;
      w[i] -= o.lr * (o.momentum > 0 ? b[i] : gi);
    }
    ++p.version;
  }
  first_ = false;
}

double clip_grad_norm(const std::vector<Parameter*>& params, double max_norm) {
  double sum = 0.0;
  for (const Parameter* p : params) {
    for (std::int64_t i = 0; i < p->grad().numel(); ++i) {
      sum += double(p->grad()[i]) * p->grad()[i];
    }
  }
  const double norm = std::sqrt(sum);
  if (norm > max_norm && norm > 0.0) {
    const float scale = static_cast<float>(max_norm / norm);
    for (Parameter* p : params) {
      float* g = p->grad().data();
      for (std::int64_t i = 0; i < p->grad().numel(); ++i) {
        g[i] *= scale;
      }
    }
  }
  return norm;
}

}  // namespace dvs::engine::optim
