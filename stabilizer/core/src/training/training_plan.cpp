#include "dvs/core/training/training_plan.hpp"

#include <cstdio>
#include <functional>
#include <sstream>

#include "dvs/core/training/gyro_corruption.hpp"
#include "dvs/engine/nn/init.hpp"

namespace dvs::core::training {
namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.5g", v);
  return b;
}

std::string stages_text(const std::array<int, 3>& s) {
  return std::to_string(s[0]) + "," + std::to_string(s[1]) + "," + std::to_string(s[2]);
}

std::array<int, 3> parse_stages(const std::string& v) {
  std::vector<int> parsed;
  std::stringstream ss(v);
  std::string part;
  while (std::getline(ss, part, ',')) {
    parsed.push_back(std::stoi(part));
  }
  if (parsed.size() != 3 || parsed[0] < 0 || parsed[1] < 0 || parsed[2] < 0) {
    throw std::invalid_argument(v);
  }
  return {parsed[0], parsed[1], parsed[2]};
}

std::string corruption_text(const std::string& spec) {
  return spec.empty() ? std::string() : to_string(parse_gyro_corruption(spec));
}

}  // namespace

std::uint64_t TrainingPlan::total() const {
  return static_cast<std::uint64_t>(stages[0]) + stages[1] + stages[2];
}

int TrainingPlan::stage_of(std::uint64_t u) const {
  return u < static_cast<std::uint64_t>(stages[0])               ? 1
         : u < static_cast<std::uint64_t>(stages[0] + stages[1]) ? 2
                                                                 : 3;
}

float TrainingPlan::lr_at(std::uint64_t u) const {
  return static_cast<float>(u >= total() / 2 ? lr / 2 : lr);
}

std::vector<ClipRef> TrainingPlan::draw_batch(const std::vector<ClipRef>& pool,
                                              std::uint64_t u) const {
  engine::nn::Rng rng(seed ^ ((u + 1) * 0xA24BAED4963EE407ULL));
  std::vector<ClipRef> out;
  for (int b = 0; b < batch; ++b) {
    out.push_back(pool[static_cast<std::size_t>(rng.next_u64() % pool.size())]);
  }
  return out;
}

TrainerOptions trainer_options(const TrainingPlan& plan, const model::ModelOptions& model) {
  TrainerOptions to;
  to.model = model;
  to.clip_length = plan.clip;
  to.threads = plan.threads;
  to.adam.lr = static_cast<float>(plan.lr);
  to.adam.weight_decay = static_cast<float>(plan.wd);
  to.adam.decoupled = plan.adamw;
  to.perturb_deg = plan.perturb_deg;
  to.centring_weight = plan.centring;
  to.centring_sigma_steps = plan.centring_sigma;
  to.flow_weight = plan.flow_weight;
  to.c1_weight = plan.c1_weight;
  to.c2_weight = plan.c2_weight;
  to.protrusion.inset = plan.protrusion_inset;
  to.protrusion.margin = plan.protrusion_margin;
  to.clip_grad_norm = plan.clip_grad;
  to.measured_probability = parse_gyro_corruption(plan.gyro_corrupt).probability;
  to.seed = plan.seed;
  return to;
}

std::map<std::string, std::string> plan_header(const TrainingPlan& p) {
  std::map<std::string, std::string> h;
  h["train.stages"] = stages_text(p.stages);
  h["train.batch"] = std::to_string(p.batch);
  h["train.clip"] = std::to_string(p.clip);
  h["train.seed"] = std::to_string(p.seed);
  h["train.lr"] = fmt(p.lr);
  h["train.wd"] = fmt(p.wd);
  h["train.centring"] = fmt(p.centring);
  h["train.centring_sigma"] = fmt(p.centring_sigma);
  h["train.flow_weight"] = fmt(p.flow_weight);
  h["train.c1_weight"] = fmt(p.c1_weight);
  h["train.c2_weight"] = fmt(p.c2_weight);
  h["train.protrusion_inset"] = fmt(p.protrusion_inset);
  h["train.protrusion_margin"] = fmt(p.protrusion_margin);
  if (p.clip_grad > 0.0) {
    h["train.clip_grad"] = fmt(p.clip_grad);
  }
  if (p.adamw) {
    h.emplace("train.adamw", "1");
  }
  if (parse_gyro_corruption(p.gyro_corrupt).enabled()) {
    h["train.gyro_corrupt"] = corruption_text(p.gyro_corrupt);
  }
  return h;
}

const std::map<std::string, std::string>& plan_options() {
  static const std::map<std::string, std::string> options = {
      {"train.stages", "--stages"},
      {"train.batch", "--batch"},
      {"train.clip", "--clip"},
      {"train.seed", "--seed"},
      {"train.lr", "--lr"},
      {"train.wd", "--wd"},
      {"train.centring", "--centring"},
      {"train.centring_sigma", "--centring-sigma"},
      {"train.flow_weight", "--flow-weight"},
      {"train.c1_weight", "--c1-weight"},
      {"train.c2_weight", "--c2-weight"},
      {"train.protrusion_inset", "--protrusion-inset"},
      {"train.protrusion_margin", "--protrusion-margin"},
      {"train.clip_grad", "--clip-grad"},
      {"train.adamw", "--adamw"},
      {"train.gyro_corrupt", "--gyro-corrupt"}};
  return options;
}

void adopt_plan(const std::map<std::string, std::string>& h, const std::string& path,
                const std::map<std::string, std::string>& given, TrainingPlan& p) {
  const auto adopt = [&](const char* key, const std::string& current,
                         const std::function<void(const std::string&)>& set) {
    const auto it = h.find(key);
    if (it == h.end()) {
      return;
    }
    if (const auto option = given.find(key); option != given.end() && current != it->second) {
      throw PlanConflict(
          option->second + " " + current + " differs from the checkpoint's " + it->second + " (" +
          path + "): a resumed run continues the checkpoint's schedule; drop " + option->second);
    }
    try {
      set(it->second);
    } catch (const std::exception&) {
      throw std::runtime_error(path + ": bad " + key + " '" + it->second + "'");
    }
  };
  const auto whole = [](auto& field) {
    return [&field](const std::string& v) {
      field = static_cast<std::remove_reference_t<decltype(field)>>(std::stoull(v));
    };
  };
  const auto real = [](double& field) {
    return [&field](const std::string& v) { field = std::stod(v); };
  };
  adopt("train.stages", stages_text(p.stages),
        [&](const std::string& v) { p.stages = parse_stages(v); });
  adopt("train.batch", std::to_string(p.batch), whole(p.batch));
  adopt("train.clip", std::to_string(p.clip), whole(p.clip));
  adopt("train.seed", std::to_string(p.seed), whole(p.seed));
  adopt("train.lr", fmt(p.lr), real(p.lr));
  adopt("train.wd", fmt(p.wd), real(p.wd));
  adopt("train.centring", fmt(p.centring), real(p.centring));
  adopt("train.centring_sigma", fmt(p.centring_sigma), real(p.centring_sigma));
  adopt("train.flow_weight", fmt(p.flow_weight), real(p.flow_weight));
  adopt("train.c1_weight", fmt(p.c1_weight), real(p.c1_weight));
  adopt("train.c2_weight", fmt(p.c2_weight), real(p.c2_weight));
  adopt("train.protrusion_inset", fmt(p.protrusion_inset), real(p.protrusion_inset));
  adopt("train.protrusion_margin", fmt(p.protrusion_margin), real(p.protrusion_margin));
  // Written only by runs that set them, so older checkpoints resume with them off.
  adopt("train.clip_grad", fmt(p.clip_grad), real(p.clip_grad));
  adopt("train.adamw", p.adamw ? "1" : "0", [&](const std::string& v) { p.adamw = v == "1"; });
  adopt("train.gyro_corrupt", corruption_text(p.gyro_corrupt),
        [&](const std::string& v) { p.gyro_corrupt = v; });
}

void check_resumed_model(const model::ModelOptions& m, const ModelRequest& asked,
                         const std::string& path) {
  const HistoryParams& h = m.history;
  if ((asked.past_real && *asked.past_real != h.past_real) ||
      (asked.future_real && *asked.future_real != h.future_real)) {
    throw std::invalid_argument("--past-real/--future-real: " + path + " was trained with " +
                                std::to_string(h.past_real) + "/" + std::to_string(h.future_real) +
                                " real poses");
  }
  if (asked.base && (!m.base || asked.base->sigma_ns != m.base->sigma_ns ||
                     asked.base->lookahead_ns != m.base->lookahead_ns)) {
    throw PlanConflict("--gaussian-base " + asked.base_text + " differs from the checkpoint's (" +
                       path + "): a resumed run continues the checkpoint's model; drop it");
  }
  if (asked.flow_input && *asked.flow_input != m.flow_input) {
    throw PlanConflict(std::string("--flow-input ") + model::to_string(*asked.flow_input) +
                       " differs from the checkpoint's " + model::to_string(m.flow_input) + " (" +
                       path +
                       "): a resumed run continues the checkpoint's model; drop --flow-input");
  }
}

}  // namespace dvs::core::training
