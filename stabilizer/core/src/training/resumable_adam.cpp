#include "dvs/core/training/resumable_adam.hpp"

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace dvs::core::training {

ResumableAdam::ResumableAdam(std::vector<engine::Parameter*> params,
                             const engine::optim::AdamOptions& options)
    : params_(std::move(params)), options_(options) {
  for (const engine::Parameter* p : params_) {
    m_.emplace_back(static_cast<std::size_t>(p->value.numel()), 0.0f);
    v_.emplace_back(static_cast<std::size_t>(p->value.numel()), 0.0f);
  }
}

void ResumableAdam::step() {
  ++t_;
  const engine::optim::AdamOptions& o = options_;
  const double c1 = 1.0 - std::pow(double(o.beta1), double(t_));
  const double c2 = 1.0 - std::pow(double(o.beta2), double(t_));
  const float step_size = static_cast<float>(o.lr / c1);
  const float inv_sqrt_c2 = static_cast<float>(1.0 / std::sqrt(c2));
  for (std::size_t k = 0; k < params_.size(); ++k) {
    engine::Parameter& p = *params_[k];
    float* w = p.value.data();
    const float* g = p.grad.data();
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

engine::io::WeightFile ResumableAdam::state() const {
  engine::io::WeightFile f;
  f.header["architecture"] = "dvs-adam-state";
  f.header["adam.step"] = std::to_string(t_);
  for (std::size_t k = 0; k < params_.size(); ++k) {
    const engine::Shape& s = params_[k]->value.shape();
    f.tensors.push_back({"adam.m." + params_[k]->name, s, m_[k]});
    f.tensors.push_back({"adam.v." + params_[k]->name, s, v_[k]});
  }
  return f;
}

void ResumableAdam::load_state(const engine::io::WeightFile& file, std::string_view source) {
  const std::string src(source);
  const auto it = file.header.find("adam.step");
  if (it == file.header.end()) {
    throw engine::io::WeightFileError(src + ": not an Adam state (no adam.step)");
  }
  std::map<std::string, const engine::io::WeightTensor*> by_name;
  for (const auto& t : file.tensors) {
    by_name[t.name] = &t;
  }
  if (by_name.size() != 2 * params_.size()) {
    throw engine::io::WeightFileError(src + ": " + std::to_string(by_name.size()) +
                                      " moment tensors, expected " +
                                      std::to_string(2 * params_.size()));
  }
  for (std::size_t k = 0; k < params_.size(); ++k) {
    for (int which = 0; which < 2; ++which) {
      const std::string name = (which == 0 ? "adam.m." : "adam.v.") + params_[k]->name;
      const auto t = by_name.find(name);
      if (t == by_name.end() || !t->second->shape.same_dims(params_[k]->value.shape())) {
        throw engine::io::WeightFileError(src + ": missing or misshapen " + name + ", expected " +
                                          params_[k]->value.shape().to_string());
      }
    }
  }
  for (std::size_t k = 0; k < params_.size(); ++k) {
    m_[k] = by_name["adam.m." + params_[k]->name]->data;
    v_[k] = by_name["adam.v." + params_[k]->name]->data;
  }
  t_ = std::stoll(it->second);
}

}  // namespace dvs::core::training
