#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dvs/engine/autodiff/tape.hpp"
#include "dvs/engine/nn/init.hpp"
#include "dvs/engine/ops/conv.hpp"
#include "dvs/engine/ops/lstm.hpp"

namespace dvs::engine::nn {

// Layers own their parameters and record themselves on a Tape: forward computes with the tape's
// kernels (Tape::kernels(), the SIMD or reference table chosen once for its backend) and, while the
// tape records, leaves a node whose backward adds the gradients. The same calls serve inference
// (tape not recording) and training.

class Conv3x3 {
 public:
  Conv3x3(std::string name, int cin, int cout);
  // x [n][cin][h][w] -> [n][cout][h][w], ReLU applied when `relu`.
  Var forward(Tape& tape, Var x, bool relu) const;
  // x -> max-pool_k(ReLU(conv(x))) in one pass: [n][cout][h/k][w/k].
  Var forward_relu_pool(Tape& tape, Var x, int k) const;
  void init(Rng& rng);
  std::vector<Parameter*> parameters() { return {&weight, &bias}; }

  int cin, cout;
  mutable Parameter weight;  // [cout][cin][3][3]
  mutable Parameter bias;    // [cout]

 private:
  // The channels-last repacking for narrow images (see ops/conv.hpp), rebuilt when the
  // parameters' versions change; null when the kernels `k` take the other path for `s`.
  const float* channels_last(const ops::KernelTable& k, const ops::Conv3x3Shape& s) const;
  mutable AlignedFloats packed_;
  mutable std::size_t packed_floats_ = 0;
  mutable std::uint64_t packed_versions_ = ~std::uint64_t{0};
};

class Linear {
 public:
  Linear(std::string name, int in, int out);
  // x [n][in] -> [n][out], ReLU applied when `relu`.
  Var forward(Tape& tape, Var x, bool relu) const;
  void init(Rng& rng);
  std::vector<Parameter*> parameters() { return {&weight, &bias}; }

  int in, out;
  mutable Parameter weight;  // [out][in]
  mutable Parameter bias;    // [out]
};

class LstmCell {
 public:
  struct State {
    Var h, c;  // [n][hidden] each
  };
  LstmCell(std::string name, int in, int hidden);
  State forward(Tape& tape, Var x, State state) const;
  void init(Rng& rng);
  std::vector<Parameter*> parameters() { return {&w_ih, &w_hh, &b_ih, &b_hh}; }
  // The forward's packed copy of the weights, re-packed when their versions change (the
  // backward of a small batch reads its W_ih too).
  const ops::LstmPacked& packed() const;

  int in, hidden;
  mutable Parameter w_ih;  // [4*hidden][in], gates (i, f, g, o)
  mutable Parameter w_hh;  // [4*hidden][hidden]
  mutable Parameter b_ih;  // [4*hidden]
  mutable Parameter b_hh;  // [4*hidden]

 private:
  mutable ops::LstmPacked packed_;
  mutable std::uint64_t packed_versions_ = ~std::uint64_t{0};
};

// Parameter-free ops.
Var relu(Tape& tape, Var x);
Var maxpool(Tape& tape, Var x, int k);  // NCHW
Var concat(Tape& tape, Var a, Var b);   // [n][a] ++ [n][b]
// The rows of every part, in order, as one [sum of n_i][f] (each part [n_i][...] of f per row).
Var stack_rows(Tape& tape, const std::vector<Var>& parts);
Var quat_normalize(Tape& tape, Var q);  // [n][4]

}  // namespace dvs::engine::nn
