#pragma once

#include <cstddef>
#include <vector>

#include "dvs/engine/simd/level.hpp"
#include "dvs/engine/tensor.hpp"

namespace dvs::engine::ops {

// PyTorch's LSTMCell: gates = W_ih x + b_ih + W_hh h + b_hh, split (i, f, g, o), each [hidden];
//   i, f, o = sigmoid(.), g = tanh(.), c' = f*c + i*g, h' = o*tanh(c').
// W_ih is [4*hidden][in], W_hh is [4*hidden][hidden], row-major, gate blocks in that order.
struct LstmShape {
  int n = 1, in = 1, hidden = 1;
  double flops() const { return 2.0 * n * 4.0 * hidden * (in + hidden); }
  double weight_bytes() const { return 4.0 * 4.0 * hidden * (in + hidden); }
};

// `gates` (nullable, [n][4*hidden]) receives the activated gates (i, f, g, o) for backward.
void lstm_forward_reference(const LstmShape& s, const float* x, const float* h, const float* c,
                            const float* w_ih, const float* w_hh, const float* b_ih,
                            const float* b_hh, float* h_out, float* c_out, float* gates);
// Given dh_out and dc_out (either nullable = zero), accumulates (+=) dx, dh, dc and the
// parameter gradients (each nullable). `gates` and c_out come from forward. `scratch` holds
// n*4*hidden floats.
void lstm_backward_reference(const LstmShape& s, const float* x, const float* h, const float* c,
                             const float* w_ih, const float* w_hh, const float* gates,
                             const float* c_out, const float* dh_out, const float* dc_out,
                             float* dx, float* dh, float* dc, float* dw_ih, float* dw_hh,
                             float* db_ih, float* db_hh, float* scratch);

// The optimized forward reads the weights in a gate-interleaved panel layout: for each panel of
// kLstmPanelUnits hidden units, for each input k, the 4*kLstmPanelUnits weights (i, f, g, o of
// those units) lie together, so one streamed pass over the weights yields all four gates of a
// unit block and the activations are applied while the sums are still in registers.
inline constexpr int kLstmPanelUnits = 16;
struct LstmPacked {
  LstmShape shape;                 // n is ignored
  AlignedFloats w_ih, w_hh, bias;  // bias = b_ih + b_hh, packed the same way
};
LstmPacked lstm_pack(const LstmShape& s, const float* w_ih, const float* w_hh, const float* b_ih,
                     const float* b_hh);
// Re-packs into `p` (already sized for `s`) without allocating.
void lstm_repack(LstmPacked& p, const float* w_ih, const float* w_hh, const float* b_ih,
                 const float* b_hh);

void lstm_forward(const LstmShape& s, const LstmPacked& p, const float* x, const float* h,
                  const float* c, float* h_out, float* c_out, float* gates,
                  simd::Level level = simd::best_level());
// The optimized backward of one step (what lstm_backward_reference computes): the gate
// gradients in registers, then dx = dG W_ih, dh = dG W_hh and the parameter gradients as
// blocked products (ops/gemm.hpp). scratch: lstm_backward_scratch_floats(s).
std::size_t lstm_backward_scratch_floats(const LstmShape& s);
void lstm_backward(const LstmShape& s, const float* x, const float* h, const float* c,
                   const float* w_ih, const float* w_hh, const float* gates, const float* c_out,
                   const float* dh_out, const float* dc_out, float* dx, float* dh, float* dc,
                   float* dw_ih, float* dw_hh, float* db_ih, float* db_hh, float* scratch,
                   simd::Level level = simd::best_level());

// The same backward split the way training runs it. Per step, lstm_backward_inputs turns the
// saved gate activations into the gate pre-activation gradients dG in place (`gates` is
// overwritten: backward no longer needs it) and accumulates dx, dh, dc (each nullable). Once per
// clip, lstm_backward_weights adds the parameter gradients of all steps from the stacked rows
// (s.n = the number of rows: steps x batch): dW_ih += dG^T X, dW_hh += dG^T H, db += the column
// sums of dG, each one product over the whole clip instead of a rank-n update per step. With
// `store_dw_ih` / `store_dw_hh` (that gradient was zero: Parameter::zero_grad), dW_ih / dW_hh
// is written (=) instead, its old contents never read.
// `packed` (nullable: the forward's packed copy of the same weights): a batch of one or two rows
// takes dx from it (one pass over W_ih per row, which the forward has just read) instead of
// from w_ih.
std::size_t lstm_backward_inputs_scratch_floats(const LstmShape& s);
void lstm_backward_inputs(const LstmShape& s, const float* w_ih, const float* w_hh,
                          const LstmPacked* packed, const float* c, float* gates,
                          const float* c_out, const float* dh_out, const float* dc_out, float* dx,
                          float* dh, float* dc, float* scratch,
                          simd::Level level = simd::best_level());
std::size_t lstm_backward_weights_scratch_floats(const LstmShape& s);
void lstm_backward_weights(const LstmShape& s, const float* dgates, const float* x, const float* h,
                           float* dw_ih, float* dw_hh, float* db_ih, float* db_hh, float* scratch,
                           simd::Level level = simd::best_level(), bool store_dw_ih = false,
                           bool store_dw_hh = false);

}  // namespace dvs::engine::ops
