#include "dvs/core/training/resumable_adam.hpp"

#include <charconv>
#include <map>
#include <string>
#include <system_error>

namespace dvs::core::training {

ResumableAdam::ResumableAdam(std::vector<engine::Parameter*> params,
                             const engine::optim::AdamOptions& options)
    : adam_(std::move(params), options) {}

engine::io::WeightFile ResumableAdam::state() const {
  engine::optim::AdamState s = adam_.state();
  const auto& params = adam_.parameters();
  engine::io::WeightFile f;
  f.header["architecture"] = "dvs-adam-state";
  f.header["adam.step"] = std::to_string(s.steps);
  for (std::size_t k = 0; k < params.size(); ++k) {
    const engine::Shape& shape = params[k]->value.shape();
    f.tensors.push_back({"adam.m." + params[k]->name, shape, std::move(s.first_moment[k])});
    f.tensors.push_back({"adam.v." + params[k]->name, shape, std::move(s.second_moment[k])});
  }
  return f;
}

void ResumableAdam::load_state(const engine::io::WeightFile& file, std::string_view source) {
  const std::string src(source);
  const auto it = file.header.find("adam.step");
  if (it == file.header.end()) {
    throw engine::io::WeightFileError(src + ": not an Adam state (no adam.step)");
  }
  engine::optim::AdamState s;
  const std::string& step = it->second;
  const auto [end, ec] = std::from_chars(step.data(), step.data() + step.size(), s.steps);
  if (ec != std::errc() || end != step.data() + step.size() || s.steps < 0) {
    throw engine::io::WeightFileError(src + ": adam.step is '" + step +
                                      "', expected a non-negative integer");
  }
  const auto& params = adam_.parameters();
  std::map<std::string, const engine::io::WeightTensor*> by_name;
  for (const auto& t : file.tensors) {
    by_name[t.name] = &t;
  }
  if (by_name.size() != 2 * params.size()) {
    throw engine::io::WeightFileError(src + ": " + std::to_string(by_name.size()) +
                                      " moment tensors, expected " +
                                      std::to_string(2 * params.size()));
  }
  for (const engine::Parameter* p : params) {
    for (const char* prefix : {"adam.m.", "adam.v."}) {
      const std::string name = prefix + p->name;
      const auto t = by_name.find(name);
      if (t == by_name.end() || !t->second->shape.same_dims(p->value.shape()) ||
          t->second->data.size() != static_cast<std::size_t>(p->value.numel())) {
        throw engine::io::WeightFileError(src + ": missing or misshapen " + name + ", expected " +
                                          p->value.shape().to_string());
      }
      (prefix[5] == 'm' ? s.first_moment : s.second_moment).push_back(t->second->data);
    }
  }
  adam_.restore(s);
}

}  // namespace dvs::core::training
