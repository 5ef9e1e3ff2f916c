#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dvs/engine/nn/layers.hpp"

namespace dvs::engine::nn {

// The shape of the stabilization network (docs/architecture.md §4.6). Every number is a parameter;
// the defaults are the reference network.
struct NetworkConfig {
  int in_channels = 4;  // forward + backward flow
  int in_h = 270;
  int in_w = 480;
  std::vector<int> conv_channels{8, 16, 32, 64, 128};  // conv i+1 follows a pool of conv i
  int pool = 4;
  int code = 64;           // flow code width (linear after the encoder)
  int pose_features = 92;  // 84 real + 8 virtual pose floats
  std::vector<int> lstm_hidden{512, 512};
  int fc_hidden = 256;
  int out = 4;  // a quaternion, normalized

  // Spatial size after conv stage i (0-based).
  int stage_h(int i) const;
  int stage_w(int i) const;
  int encoder_features() const;  // channels x h x w after the last conv
  // key=value text form, as stored in weight files; from_text refuses unknown or missing keys.
  std::map<std::string, std::string> to_map() const;
  static NetworkConfig from_map(const std::map<std::string, std::string>& kv);
  void validate() const;  // throws std::invalid_argument naming the bad field
};

// The network as layers over a Tape. step() is one time step: the flow encoder, the concat with
// the pose features, the LSTM cells, the fully connected head and the normalization.
class Network {
 public:
  explicit Network(const NetworkConfig& config);
  const NetworkConfig& config() const { return config_; }

  // Xavier-uniform conv/linear weights (zero biases), U(+-1/sqrt(hidden)) for the LSTMs.
  void init(std::uint64_t seed);
  std::vector<Parameter*> parameters();
  void zero_grad();

  using State = std::vector<LstmCell::State>;
  // Zero h and c for every cell at batch n; they require grad only through the graph.
  State zero_state(Tape& tape, int n) const;
  // flow [n][in_channels][in_h][in_w], poses [n][pose_features] -> unit quaternions [n][4];
  // `state` is advanced in place.
  Var step(Tape& tape, Var flow, Var poses, State& state) const;
  Var encode(Tape& tape, Var flow) const;  // [n][code]

  std::vector<Conv3x3> convs;
  Linear code_fc;
  std::vector<LstmCell> cells;
  Linear fc1;
  Linear fc2;

 private:
  // The conv stages of flow [n][...]: [n][encoder_features].
  Var conv_features(Tape& tape, Var flow) const;

  NetworkConfig config_;
};

}  // namespace dvs::engine::nn
