#include "dvs/engine/nn/network.hpp"

#include <cstring>
#include <stdexcept>

namespace dvs::engine::nn {
namespace {

std::string join(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) {
      s += ',';
    }
    s += std::to_string(v[i]);
  }
  return s;
}

int parse_int(const std::string& key, const std::string& text) {
  std::size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) {
    throw std::invalid_argument("network config: '" + key + "' must be an integer, got '" + text +
                                "'");
  }
  return v;
}

std::vector<int> parse_list(const std::string& key, const std::string& text) {
  std::vector<int> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::size_t end = comma == std::string::npos ? text.size() : comma;
    out.push_back(parse_int(key, text.substr(start, end - start)));
    if (comma == std::string::npos) {
      break;
    }
    start = comma + 1;
  }
  return out;
}

}  // namespace

int NetworkConfig::stage_h(int i) const {
  int h = in_h;
  for (int s = 0; s < i; ++s) {
    h /= pool;
  }
  return h;
}

int NetworkConfig::stage_w(int i) const {
  int w = in_w;
  for (int s = 0; s < i; ++s) {
    w /= pool;
  }
  return w;
}

int NetworkConfig::encoder_features() const {
  const int last = static_cast<int>(conv_channels.size()) - 1;
  return conv_channels.back() * stage_h(last) * stage_w(last);
}

void NetworkConfig::validate() const {
  auto positive = [](const char* name, int v, int max) {
    if (v <= 0 || v > max) {
      throw std::invalid_argument(std::string("network config: '") + name + "' = " +
                                  std::to_string(v) + ", expected 1.." + std::to_string(max));
    }
  };
  positive("in_channels", in_channels, 1024);
  positive("in_h", in_h, 1 << 14);
  positive("in_w", in_w, 1 << 14);
  positive("pool", pool, 16);
  positive("code", code, 1 << 16);
  positive("pose_features", pose_features, 1 << 16);
  positive("fc_hidden", fc_hidden, 1 << 16);
  positive("out", out, 1 << 16);
  if (conv_channels.empty() || conv_channels.size() > 16 || lstm_hidden.empty() ||
      lstm_hidden.size() > 16) {
    throw std::invalid_argument("network config: need 1..16 conv stages and 1..16 LSTM cells");
  }
  for (int c : conv_channels) {
    positive("conv_channels", c, 4096);
  }
  for (int h : lstm_hidden) {
    positive("lstm_hidden", h, 1 << 14);
  }
  const int last = static_cast<int>(conv_channels.size()) - 1;
  if (stage_h(last) < 1 || stage_w(last) < 1) {
    throw std::invalid_argument("network config: the input " + std::to_string(in_h) + "x" +
                                std::to_string(in_w) + " is too small for " +
                                std::to_string(conv_channels.size()) + " pooled stages");
  }
  if (out != 4) {
    throw std::invalid_argument("network config: 'out' must be 4 (a quaternion)");
  }
}

std::map<std::string, std::string> NetworkConfig::to_map() const {
  return {{"in_channels", std::to_string(in_channels)},
          {"in_h", std::to_string(in_h)},
          {"in_w", std::to_string(in_w)},
          {"conv_channels", join(conv_channels)},
          {"pool", std::to_string(pool)},
          {"code", std::to_string(code)},
          {"pose_features", std::to_string(pose_features)},
          {"lstm_hidden", join(lstm_hidden)},
          {"fc_hidden", std::to_string(fc_hidden)},
          {"out", std::to_string(out)}};
}

NetworkConfig NetworkConfig::from_map(const std::map<std::string, std::string>& kv) {
  NetworkConfig c;
  const NetworkConfig defaults;
  for (const auto& [key, unused] : defaults.to_map()) {
    if (!kv.count(key)) {
      throw std::invalid_argument("network config: missing key '" + key + "'");
    }
  }
  for (const auto& [key, value] : kv) {
    if (key == "in_channels") {
      c.in_channels = parse_int(key, value);
    } else if (key == "in_h") {
      c.in_h = parse_int(key, value);
    } else if (key == "in_w") {
      c.in_w = parse_int(key, value);
    } else if (key == "conv_channels") {
      c.conv_channels = parse_list(key, value);
    } else if (key == "pool") {
      c.pool = parse_int(key, value);
    } else if (key == "code") {
      c.code = parse_int(key, value);
    } else if (key == "pose_features") {
      c.pose_features = parse_int(key, value);
    } else if (key == "lstm_hidden") {
      c.lstm_hidden = parse_list(key, value);
    } else if (key == "fc_hidden") {
      c.fc_hidden = parse_int(key, value);
    } else if (key == "out") {
      c.out = parse_int(key, value);
    }
    // Other keys (the architecture name, training notes) are not shape information.
  }
  c.validate();
  return c;
}

namespace {
const NetworkConfig& validated(const NetworkConfig& c) {
  c.validate();
  return c;
}
}  // namespace

Network::Network(const NetworkConfig& config)
    : code_fc("encoder.fc", validated(config).encoder_features(), config.code),
      fc1("head.fc1", config.lstm_hidden.back(), config.fc_hidden),
      fc2("head.fc2", config.fc_hidden, config.out),
      config_(config) {
  int cin = config.in_channels;
  for (std::size_t i = 0; i < config.conv_channels.size(); ++i) {
    convs.emplace_back("encoder.conv" + std::to_string(i), cin, config.conv_channels[i]);
    cin = config.conv_channels[i];
  }
  int in = config.pose_features + config.code;
  for (std::size_t i = 0; i < config.lstm_hidden.size(); ++i) {
    cells.emplace_back("head.lstm" + std::to_string(i), in, config.lstm_hidden[i]);
    in = config.lstm_hidden[i];
  }
}

void Network::init(std::uint64_t seed) {
  Rng rng(seed);
  for (auto& c : convs) {
    c.init(rng);
  }
  code_fc.init(rng);
  for (auto& c : cells) {
    c.init(rng);
  }
  fc1.init(rng);
  fc2.init(rng);
}

std::vector<Parameter*> Network::parameters() {
  std::vector<Parameter*> out;
  auto add = [&](std::vector<Parameter*> ps) { out.insert(out.end(), ps.begin(), ps.end()); };
  for (auto& c : convs) {
    add(c.parameters());
  }
  add(code_fc.parameters());
  for (auto& c : cells) {
    add(c.parameters());
  }
  add(fc1.parameters());
  add(fc2.parameters());
  return out;
}

void Network::zero_grad() {
  for (Parameter* p : parameters()) {
    p->zero_grad();
  }
}

Network::State Network::zero_state(Tape& tape, int n) const {
  State s;
  for (const auto& c : cells) {
    s.push_back({tape.make_zeroed(Shape::nc(n, c.hidden), false),
                 tape.make_zeroed(Shape::nc(n, c.hidden), false)});
  }
  return s;
}

Var Network::conv_features(Tape& tape, Var flow) const {
  Var x = flow;
  const std::size_t stages = convs.size();
  for (std::size_t i = 0; i + 1 < stages; ++i) {
    // conv_i + ReLU, then the next stage's max-pool, in one pass.
    x = convs[i].forward_relu_pool(tape, x, config_.pool);
  }
  x = convs[stages - 1].forward(tape, x, true);
  const Shape& s = tape.shape(x);
  return tape.reshape(x, Shape::nc(s[0], s.numel() / s[0]));
}

Var Network::encode(Tape& tape, Var flow) const {
  const std::int64_t n = tape.shape(flow)[0];
  if (n == 1) {
    return code_fc.forward(tape, conv_features(tape, flow), true);
  }
  // One sample at a time through the conv stages: each stage then reads its input while it is
  // still in cache, and so does the backward (which walks the nodes in reverse). A batch-wide
  // stage's output (4 MB for the first at batch 16) would go through memory in between.
  std::vector<Var> features;
  features.reserve(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    features.push_back(conv_features(tape, tape.rows(flow, i, 1)));
  }
  return code_fc.forward(tape, stack_rows(tape, features), true);
}

Var Network::step(Tape& tape, Var flow, Var poses, State& state) const {
  const Var code = encode(tape, flow);
  Var x = concat(tape, poses, code);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    state[i] = cells[i].forward(tape, x, state[i]);
    x = state[i].h;
  }
  x = fc1.forward(tape, x, true);
  x = fc2.forward(tape, x, false);
  return quat_normalize(tape, x);
}

}  // namespace dvs::engine::nn
