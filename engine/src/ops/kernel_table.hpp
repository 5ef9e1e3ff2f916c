#pragma once

// The backend decided once: the table of op functions a Tape runs, filled when the tape is set
// up (Tape(recording, backend), set_backend) from its Backend, the way XNNPACK's
// src/configs/*-config.c fill a config once. The layers (nn/layers.cpp) call through it and
// never ask which backend they run on. One table holds the plain references, one per SIMD level
// holds the kernels of that level; the entries of each table share one signature, so a scratch
// size or a repacked weight that one backend needs and the other does not is an entry too.

#include <cstddef>
#include <cstdint>

#include "dvs/engine/ops/conv.hpp"
#include "dvs/engine/ops/linear.hpp"
#include "dvs/engine/ops/lstm.hpp"
#include "dvs/engine/ops/pool.hpp"
#include "dvs/engine/simd/level.hpp"

namespace dvs::engine::ops {

// The weight gradients of an LSTM cell, dw_ih, dw_hh, db_ih, db_hh, to add to.
struct LstmWeightGrads {
  float *dw_ih, *dw_hh, *db_ih, *db_hh;
};

// One LSTM step's backward: the forward's inputs and gate activations, the output gradients,
// and the input gradients to add to (dx, dh, dc nullable). The weight gradients are asked for
// (weight_grads(cell)) only by a backend that adds them in the step: asking materializes a
// pending zero (Parameter::zero_grad), which a deferring backend stores over instead.
struct LstmBackwardArgs {
  const float *x, *h, *c;
  const float *w_ih, *w_hh;
  const LstmPacked* packed;
  float* gates;  // [n][4H]; a deferring backward overwrites it with the gate gradients
  const float *c_out, *dh_out, *dc_out;
  float *dx, *dh, *dc;
  LstmWeightGrads (*weight_grads)(const void* cell);
  const void* cell;
};

struct KernelTable {
  // conv3x3 (+ ReLU), [n][cin][h][w] -> [n][cout][h][w]. `channels_last` is the layer's repacked
  // weights (conv3x3_pack_channels_last) where conv3x3_prefers_channels_last, else null.
  bool (*conv3x3_prefers_channels_last)(const Conv3x3Shape& s);
  std::size_t (*conv3x3_forward_scratch_floats)(const Conv3x3Shape& s);
  void (*conv3x3_forward)(const Conv3x3Shape& s, const float* x, const float* weight,
                          const float* bias, float* y, bool relu, float* scratch,
                          const float* channels_last);
  std::size_t (*conv3x3_backward_scratch_floats)(const Conv3x3Shape& s);
  void (*conv3x3_backward)(const Conv3x3Shape& s, const float* x, const float* weight,
                           const float* dy, float* dx, float* dweight, float* dbias,
                           float* scratch);

  // Fused conv3x3 + ReLU + max-pool k, argmax nullable.
  std::size_t (*conv3x3_relu_maxpool_forward_scratch_floats)(const Conv3x3Shape& s);
  void (*conv3x3_relu_maxpool_forward)(const Conv3x3Shape& s, int k, const float* x,
                                       const float* weight, const float* bias, float* y,
                                       std::uint8_t* argmax, float* scratch,
                                       const float* channels_last);
  std::size_t (*conv3x3_relu_maxpool_backward_scratch_floats)(const Conv3x3Shape& s);
  void (*conv3x3_relu_maxpool_backward)(const Conv3x3Shape& s, int k, const float* x,
                                        const float* weight, const float* y, const float* dy,
                                        const std::uint8_t* argmax, float* dx, float* dweight,
                                        float* dbias, float* scratch);

  void (*linear_forward)(const LinearShape& s, const float* x, const float* weight,
                         const float* bias, float* y, bool relu);
  void (*linear_backward)(const LinearShape& s, const float* x, const float* weight,
                          const float* dy, float* dx, float* dweight, float* dbias);

  // The LSTM forward reads the packed weights (SIMD) or the plain ones (reference).
  void (*lstm_forward)(const LstmShape& s, const LstmPacked& packed, const float* x, const float* h,
                       const float* c, const float* w_ih, const float* w_hh, const float* b_ih,
                       const float* b_hh, float* h_out, float* c_out, float* gates);
  // Returns true when it left the weight gradients for later: the gates then hold the gate
  // gradients, and lstm_backward_weights adds the weight gradients of every step at once.
  std::size_t (*lstm_backward_scratch_floats)(const LstmShape& s);
  bool (*lstm_backward)(const LstmShape& s, const LstmBackwardArgs& a, float* scratch);
  void (*lstm_backward_weights)(const LstmShape& s, const float* dgates, const float* x,
                                const float* h, float* dw_ih, float* dw_hh, float* db_ih,
                                float* db_hh, float* scratch, bool store_dw_ih, bool store_dw_hh);

  void (*relu_forward)(const float* x, float* y, std::size_t n);
  void (*relu_backward)(const float* y, const float* dy, float* dx, std::size_t n);
  void (*maxpool_forward)(const MaxPoolShape& s, const float* x, float* y, std::uint8_t* argmax);
  void (*maxpool_backward)(const MaxPoolShape& s, const float* dy, const std::uint8_t* argmax,
                           float* dx);
  void (*concat_forward)(const float* a, std::size_t na, const float* b, std::size_t nb, float* y,
                         std::size_t rows);
  void (*concat_backward)(const float* dy, std::size_t na, std::size_t nb, float* da, float* db,
                          std::size_t rows);
  void (*quat_normalize_forward)(const float* q, float* y, std::size_t rows);
  void (*quat_normalize_backward)(const float* q, const float* dy, float* dq, std::size_t rows);
};

// The references, or the kernels of `level` (one the build has; see simd::best_level()).
const KernelTable& kernel_table(simd::Level level, bool reference);

}  // namespace dvs::engine::ops
