#include "dvs/core/model/stab_model.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "dvs/core/smoothing/baselines.hpp"
#include "dvs/engine/io/weights_file.hpp"

namespace dvs::core::model {
namespace {

using engine::Shape;
using engine::Tape;
using engine::Var;

long parse_long(const std::string& key, const std::string& text) {
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) {
    throw std::invalid_argument("model header: '" + key + "' must be an integer, got '" + text +
                                "'");
  }
  return v;
}

double parse_threshold(const std::string& key, const std::string& text) {
  std::size_t used = 0;
  double v = -1.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v) || v < 0.0 || v > 0.1) {
    throw std::invalid_argument("model header: '" + key + "' must be a number in [0, 0.1], got '" +
                                text + "'");
  }
  return v;
}

std::string exact_decimal(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::map<std::string, std::string> model_header(const ModelOptions& o) {
  std::map<std::string, std::string> h{
      {"model.use_flow", o.use_flow ? "1" : "0"},
      {"model.step_ns", std::to_string(o.history.step_ns)},
      {"model.past_real", std::to_string(o.history.past_real)},
      {"model.future_real", std::to_string(o.history.future_real)},
      {"model.past_virtual", std::to_string(o.history.past_virtual)},
      {"model.soft_threshold", exact_decimal(o.output.soft_threshold)}};
  if (o.flow_input != FlowInputKind::kRaw) {
    h["model.flow_input"] = to_string(o.flow_input);
  }
  if (o.base) {
    h["model.base_sigma_ns"] = std::to_string(o.base->sigma_ns);
    h["model.base_lookahead_ns"] = std::to_string(o.base->lookahead_ns);
  }
  return h;
}

ModelOptions model_options_from_header(const std::map<std::string, std::string>& header) {
  ModelOptions o;
  auto get = [&](const char* key, long fallback) {
    const auto it = header.find(key);
    return it == header.end() ? fallback : parse_long(key, it->second);
  };
  o.use_flow = get("model.use_flow", 1) != 0;
  o.history.step_ns = get("model.step_ns", o.history.step_ns);
  o.history.past_real = static_cast<int>(get("model.past_real", o.history.past_real));
  o.history.future_real = static_cast<int>(get("model.future_real", o.history.future_real));
  o.history.past_virtual = static_cast<int>(get("model.past_virtual", o.history.past_virtual));
  o.history.validate();
  if (const auto fi = header.find("model.flow_input"); fi != header.end()) {
    try {
      o.flow_input = flow_input_kind_from_string(fi->second);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("model header: ") + e.what());
    }
  }
  const bool has_sigma = header.count("model.base_sigma_ns") != 0;
  if (has_sigma != (header.count("model.base_lookahead_ns") != 0)) {
    throw std::invalid_argument(
        "model header: model.base_sigma_ns and model.base_lookahead_ns come together");
  }
  if (has_sigma) {
    ModelOptions::GaussianBase b;
    b.sigma_ns = get("model.base_sigma_ns", 0);
    b.lookahead_ns = get("model.base_lookahead_ns", -1);
    validate_base(b);
    o.base = b;
  }
  // Files from before the key existed were made for the reference's inference threshold.
  const auto st = header.find("model.soft_threshold");
  o.output.soft_threshold =
      st == header.end() ? kReferenceSoftThreshold : parse_threshold(st->first, st->second);
  return o;
}

void validate_base(const ModelOptions::GaussianBase& b) {
  // Up to 10 s each: a smoother's scale, and the bound keeps 3σ far from overflow.
  if (b.sigma_ns < 1'000'000 || b.sigma_ns > 10'000'000'000) {
    throw std::invalid_argument("model base: sigma must be in [1 ms, 10 s], got " +
                                std::to_string(b.sigma_ns) + " ns");
  }
  if (b.lookahead_ns < 0 || b.lookahead_ns > 10'000'000'000) {
    throw std::invalid_argument("model base: look-ahead must be in [0, 10 s], got " +
                                std::to_string(b.lookahead_ns) + " ns");
  }
}

namespace {
smoothing::GaussianOptions base_smoother(const ModelOptions::GaussianBase& b) {
  smoothing::GaussianOptions g;
  g.sigma_ns = b.sigma_ns;
  g.max_future_ns = b.lookahead_ns;
  return g;
}
}  // namespace

Quat step_base_pose(const ModelOptions& options, const PoseSource& real, TimeNs t,
                    const Quat& previous_virtual) {
  if (!options.base) {
    return previous_virtual;
  }
  const smoothing::GaussianOptions g = base_smoother(*options.base);
  const smoothing::OrientationFn fn = [&real](TimeNs s) { return real.at(s).q; };
  // At an end of the log both windows shrink to the data (gaussian_smoothed), with the same
  // span, so the carried step stays continuous; the network's own real-pose inputs past an end
  // are the held poses (pose_history.hpp's clamp), as a live stream's newest pose is held.
  const Quat now = smoothing::gaussian_smoothed(fn, t, g, real.span());
  const Quat before = smoothing::gaussian_smoothed(fn, t - options.history.step_ns, g, real.span());
  return normalized(previous_virtual * conjugate(before) * now);
}

TimeNs base_history_ns(const ModelOptions& options) {
  if (!options.base) {
    return 0;
  }
  return smoothing::gaussian_history_ns(base_smoother(*options.base));
}

TimeNs base_lookahead_ns(const ModelOptions& options) {
  return options.base ? options.base->lookahead_ns : 0;
}

engine::nn::NetworkConfig network_config_for_flow(int h, int w) {
  engine::nn::NetworkConfig c;
  c.in_h = h;
  c.in_w = w;
  int pools = 0;
  while (pools < 4 && h / c.pool >= 1 && w / c.pool >= 1) {
    h /= c.pool;
    w /= c.pool;
    ++pools;
  }
  c.conv_channels.resize(static_cast<std::size_t>(pools) + 1);
  c.validate();
  return c;
}

std::size_t pose_feature_count(const HistoryParams& params) {
  return params.real_floats() + params.virtual_floats();
}

HistoryStatus pose_features(const PoseSource& real, const PoseSource& virtual_poses, TimeNs t,
                            const HistoryParams& params, std::span<float> out) {
  if (out.size() != pose_feature_count(params)) {
    throw std::invalid_argument("pose_features: need " +
                                std::to_string(pose_feature_count(params)) + " floats, got " +
                                std::to_string(out.size()));
  }
  HistoryStatus a = real_history_features(real, t, params, out.first(params.real_floats()));
  const HistoryStatus b =
      virtual_history_features(virtual_poses, real, t, params, out.subspan(params.real_floats()));
  a.clamped += b.clamped;
  a.empty += b.empty;
  a.virtual_from_real += b.virtual_from_real;
  return a;
}

void flow_input(std::span<const float> forward_uv, std::span<const float> backward_uv, int src_w,
                int src_h, int w, int h, std::span<float> out) {
  if (src_w < w || src_h < h || w <= 0 || h <= 0) {
    throw std::invalid_argument("flow_input: cannot shrink a " + std::to_string(src_w) + "x" +
                                std::to_string(src_h) + " flow to " + std::to_string(w) + "x" +
                                std::to_string(h));
  }
  const std::size_t src = static_cast<std::size_t>(src_w) * static_cast<std::size_t>(src_h);
  const std::size_t plane = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (forward_uv.size() != 2 * src || backward_uv.size() != 2 * src || out.size() != 4 * plane) {
    throw std::invalid_argument("flow_input: buffer sizes do not match " + std::to_string(src_w) +
                                "x" + std::to_string(src_h) + " -> " + std::to_string(w) + "x" +
                                std::to_string(h));
  }
  const std::span<const float> flows[2] = {forward_uv, backward_uv};
  for (int f = 0; f < 2; ++f) {
    for (int y = 0; y < h; ++y) {
      const int y0 = y * src_h / h, y1 = (y + 1) * src_h / h;
      for (int x = 0; x < w; ++x) {
        const int x0 = x * src_w / w, x1 = (x + 1) * src_w / w;
        double su = 0.0, sv = 0.0;
        for (int yy = y0; yy < y1; ++yy) {
          for (int xx = x0; xx < x1; ++xx) {
            const std::size_t i = 2 * (static_cast<std::size_t>(yy) * src_w + xx);
            su += finite_flow_or_zero(flows[f][i]);
            sv += finite_flow_or_zero(flows[f][i + 1]);
          }
        }
        const double n = static_cast<double>((y1 - y0) * (x1 - x0));
        const std::size_t o = static_cast<std::size_t>(y) * w + x;
        out[(2 * f) * plane + o] = static_cast<float>(su / n / src_w);
        out[(2 * f + 1) * plane + o] = static_cast<float>(sv / n / src_h);
      }
    }
  }
}

Var model_step(const engine::nn::Network& net, Tape& tape, bool use_flow, Var flow, Var poses,
               engine::nn::Network::State& state) {
  if (use_flow) {
    return net.step(tape, flow, poses, state);
  }
  // Sensor-only: the same head with a zero flow code (no encoder work, no flow needed).
  const int n = static_cast<int>(tape.shape(poses)[0]);
  const Var code = tape.make_zeroed(Shape::nc(n, net.config().code), false);
  Var x = engine::nn::concat(tape, poses, code);
  for (std::size_t i = 0; i < net.cells.size(); ++i) {
    state[i] = net.cells[i].forward(tape, x, state[i]);
    x = state[i].h;
  }
  x = net.fc1.forward(tape, x, true);
  x = net.fc2.forward(tape, x, false);
  return engine::nn::quat_normalize(tape, x);
}

OnlineModel::OnlineModel(std::unique_ptr<engine::nn::Network> net, const ModelOptions& options)
    : net_(std::move(net)),
      options_(options),
      tape_(false),
      virtual_(static_cast<std::size_t>(options.history.past_virtual) + 8) {
  options_.history.validate();
  if (net_ == nullptr) {
    throw std::invalid_argument("OnlineModel: no network");
  }
  if (static_cast<std::size_t>(net_->config().pose_features) !=
      pose_feature_count(options_.history)) {
    throw std::invalid_argument(
        "OnlineModel: the network takes " + std::to_string(net_->config().pose_features) +
        " pose floats, the history gives " + std::to_string(pose_feature_count(options_.history)));
  }
  features_.resize(pose_feature_count(options_.history));
  reset();
}

OnlineModel OnlineModel::load(const std::string& path, const std::optional<OutputOptions>& output) {
  const engine::io::WeightFile file = engine::io::load_weights(path);
  ModelOptions options = model_options_from_header(file.header);
  if (output) {
    options.output = *output;
  }
  return OnlineModel(engine::io::network_from_weights(file, path), options);
}

void OnlineModel::reset() {
  h_.clear();
  c_.clear();
  for (const auto& cell : net_->cells) {
    h_.emplace_back(static_cast<std::size_t>(cell.hidden), 0.0f);
    c_.emplace_back(static_cast<std::size_t>(cell.hidden), 0.0f);
  }
  virtual_.clear();
}

OnlineModel::Step OnlineModel::step(const PoseSource& real, TimeNs t, std::span<const float> flow) {
  const engine::nn::NetworkConfig& cfg = net_->config();
  const std::size_t flow_floats = static_cast<std::size_t>(cfg.in_channels) * cfg.in_h * cfg.in_w;
  if (options_.use_flow && flow.empty()) {
    zero_flow_.assign(flow_floats, 0.0f);
    flow = zero_flow_;
  }
  if (options_.use_flow && flow.size() != flow_floats) {
    throw std::invalid_argument("OnlineModel::step: the model needs a flow input of " +
                                std::to_string(flow_floats) + " floats, got " +
                                std::to_string(flow.size()));
  }
  Step out;
  out.status = pose_features(real, virtual_, t, options_.history, features_);
  tape_.clear();
  const Var poses = tape_.constant(features_.data(), Shape::nc(1, cfg.pose_features));
  Var flow_var;
  if (options_.use_flow) {
    flow_var = tape_.constant(flow.data(), Shape::nchw(1, cfg.in_channels, cfg.in_h, cfg.in_w));
  }
  engine::nn::Network::State state;
  for (std::size_t i = 0; i < h_.size(); ++i) {
    const int hidden = net_->cells[i].hidden;
    state.push_back({tape_.constant(h_[i].data(), Shape::nc(1, hidden)),
                     tape_.constant(c_[i].data(), Shape::nc(1, hidden))});
  }
  const Var dq = model_step(*net_, tape_, options_.use_flow, flow_var, poses, state);
  for (std::size_t i = 0; i < h_.size(); ++i) {
    const float* hn = tape_.data(state[i].h);
    const float* cn = tape_.data(state[i].c);
    std::copy(hn, hn + h_[i].size(), h_[i].begin());
    std::copy(cn, cn + c_[i].size(), c_[i].begin());
  }
  const float* d = tape_.data(dq);
  out.delta = normalized(Quat{d[0], d[1], d[2], d[3]});
  const PoseLookup prev = virtual_pose_at(virtual_, real, t - options_.history.step_ns, nullptr);
  out.virtual_pose =
      apply_network_output(out.delta, step_base_pose(options_, real, t, prev.q), options_.output);
  virtual_.push({t, out.virtual_pose});
  virtual_.evict_before(t - (options_.history.past_virtual + 2) * options_.history.step_ns);
  return out;
}

}  // namespace dvs::core::model
