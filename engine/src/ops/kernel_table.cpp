#include "kernel_table.hpp"

#include "dvs/engine/ops/elementwise.hpp"
#include "dvs/engine/simd/dispatch.hpp"

namespace dvs::engine::ops {
namespace {

// ---- the plain references ----
std::size_t no_scratch(const Conv3x3Shape&) {
  return 0;
}
bool never_channels_last(const Conv3x3Shape&) {
  return false;
}

void ref_conv3x3_forward(const Conv3x3Shape& s, const float* x, const float* weight,
                         const float* bias, float* y, bool relu, float*, const float*) {
  conv3x3_forward_reference(s, x, weight, bias, y);
  if (relu) {
    relu_forward_reference(y, y, s.out_numel());
  }
}
void ref_conv3x3_backward(const Conv3x3Shape& s, const float* x, const float* weight,
                          const float* dy, float* dx, float* dweight, float* dbias, float*) {
  conv3x3_backward_reference(s, x, weight, dy, dx, dweight, dbias);
}

// The unfused chain: the conv's output lives in the scratch.
std::size_t ref_conv_pool_scratch_floats(const Conv3x3Shape& s) {
  return s.out_numel();
}
void ref_conv3x3_relu_maxpool_forward(const Conv3x3Shape& s, int k, const float* x,
                                      const float* weight, const float* bias, float* y,
                                      std::uint8_t* argmax, float* conv, const float*) {
  conv3x3_forward_reference(s, x, weight, bias, conv);
  relu_forward_reference(conv, conv, s.out_numel());
  maxpool_forward_reference(MaxPoolShape{s.n * s.cout, s.h, s.w, k}, conv, y, argmax);
}
void ref_conv3x3_relu_maxpool_backward(const Conv3x3Shape& s, int k, const float* x,
                                       const float* weight, const float* y, const float* dy,
                                       const std::uint8_t* argmax, float* dx, float* dweight,
                                       float* dbias, float*) {
  conv3x3_relu_maxpool_backward_reference(s, k, x, weight, y, dy, argmax, dx, dweight, dbias);
}

void ref_linear_forward(const LinearShape& s, const float* x, const float* weight,
                        const float* bias, float* y, bool relu) {
  linear_forward_reference(s, x, weight, bias, y);
  if (relu) {
    relu_forward_reference(y, y, std::size_t(s.n) * s.out);
  }
}

void ref_lstm_forward(const LstmShape& s, const LstmPacked&, const float* x, const float* h,
                      const float* c, const float* w_ih, const float* w_hh, const float* b_ih,
                      const float* b_hh, float* h_out, float* c_out, float* gates) {
  lstm_forward_reference(s, x, h, c, w_ih, w_hh, b_ih, b_hh, h_out, c_out, gates);
}
std::size_t ref_lstm_backward_scratch_floats(const LstmShape& s) {
  return std::size_t(s.n) * 4 * s.hidden;
}
bool ref_lstm_backward(const LstmShape& s, const LstmBackwardArgs& a, float* scratch) {
  const LstmWeightGrads g = a.weight_grads(a.cell);
  lstm_backward_reference(s, a.x, a.h, a.c, a.w_ih, a.w_hh, a.gates, a.c_out, a.dh_out, a.dc_out,
                          a.dx, a.dh, a.dc, g.dw_ih, g.dw_hh, g.db_ih, g.db_hh, scratch);
  return false;  // the weight gradients are done
}

constexpr KernelTable kReference{
    never_channels_last,
    no_scratch,
    ref_conv3x3_forward,
    no_scratch,
    ref_conv3x3_backward,
    ref_conv_pool_scratch_floats,
    ref_conv3x3_relu_maxpool_forward,
    no_scratch,
    ref_conv3x3_relu_maxpool_backward,
    ref_linear_forward,
    linear_backward_reference,
    ref_lstm_forward,
    ref_lstm_backward_scratch_floats,
    ref_lstm_backward,
    nullptr,  // never deferred: ref_lstm_backward adds the weight gradients itself
    relu_forward_reference,
    relu_backward_reference,
    maxpool_forward_reference,
    maxpool_backward_reference,
    concat_forward_reference,
    concat_backward_reference,
    quat_normalize_forward_reference,
    quat_normalize_backward_reference,
};

// ---- the kernels of one SIMD level L ----
template <simd::Level L>
struct Simd {
  static void conv3x3_forward(const Conv3x3Shape& s, const float* x, const float* weight,
                              const float* bias, float* y, bool relu, float* scratch,
                              const float* channels_last) {
    ops::conv3x3_forward(s, x, weight, bias, y, relu, scratch, L, channels_last);
  }
  static void conv3x3_backward(const Conv3x3Shape& s, const float* x, const float* weight,
                               const float* dy, float* dx, float* dweight, float* dbias,
                               float* scratch) {
    ops::conv3x3_backward(s, x, weight, dy, dx, dweight, dbias, scratch, L);
  }
  static void conv3x3_relu_maxpool_forward(const Conv3x3Shape& s, int k, const float* x,
                                           const float* weight, const float* bias, float* y,
                                           std::uint8_t* argmax, float* scratch,
                                           const float* channels_last) {
    ops::conv3x3_relu_maxpool_forward(s, k, x, weight, bias, y, argmax, scratch, L, channels_last);
  }
  static void conv3x3_relu_maxpool_backward(const Conv3x3Shape& s, int k, const float* x,
                                            const float* weight, const float* y, const float* dy,
                                            const std::uint8_t* argmax, float* dx, float* dweight,
                                            float* dbias, float* scratch) {
    ops::conv3x3_relu_maxpool_backward(s, k, x, weight, y, dy, argmax, dx, dweight, dbias, scratch,
                                       L);
  }
  static void linear_forward(const LinearShape& s, const float* x, const float* weight,
                             const float* bias, float* y, bool relu) {
    ops::linear_forward(s, x, weight, bias, y, relu, L);
  }
  static void linear_backward(const LinearShape& s, const float* x, const float* weight,
                              const float* dy, float* dx, float* dweight, float* dbias) {
    ops::linear_backward(s, x, weight, dy, dx, dweight, dbias, L);
  }
  static void lstm_forward(const LstmShape& s, const LstmPacked& packed, const float* x,
                           const float* h, const float* c, const float*, const float*, const float*,
                           const float*, float* h_out, float* c_out, float* gates) {
    ops::lstm_forward(s, packed, x, h, c, h_out, c_out, gates, L);
  }
  // Gate gradients and input gradients now; the weight gradients of every step at the end.
  static bool lstm_backward(const LstmShape& s, const LstmBackwardArgs& a, float* scratch) {
    ops::lstm_backward_inputs(s, a.w_ih, a.w_hh, a.packed, a.c, a.gates, a.c_out, a.dh_out,
                              a.dc_out, a.dx, a.dh, a.dc, scratch, L);
    return true;
  }
  static void lstm_backward_weights(const LstmShape& s, const float* dgates, const float* x,
                                    const float* h, float* dw_ih, float* dw_hh, float* db_ih,
                                    float* db_hh, float* scratch, bool store_dw_ih,
                                    bool store_dw_hh) {
    ops::lstm_backward_weights(s, dgates, x, h, dw_ih, dw_hh, db_ih, db_hh, scratch, L, store_dw_ih,
                               store_dw_hh);
  }
  static void relu_forward(const float* x, float* y, std::size_t n) {
    ops::relu_forward(x, y, n, L);
  }
  static void relu_backward(const float* y, const float* dy, float* dx, std::size_t n) {
    ops::relu_backward(y, dy, dx, n, L);
  }
  static void maxpool_forward(const MaxPoolShape& s, const float* x, float* y,
                              std::uint8_t* argmax) {
    ops::maxpool_forward(s, x, y, argmax, L);
  }
  static void maxpool_backward(const MaxPoolShape& s, const float* dy, const std::uint8_t* argmax,
                               float* dx) {
    ops::maxpool_backward(s, dy, argmax, dx, L);
  }
  static void concat_forward(const float* a, std::size_t na, const float* b, std::size_t nb,
                             float* y, std::size_t rows) {
    ops::concat_forward(a, na, b, nb, y, rows, L);
  }
  static void concat_backward(const float* dy, std::size_t na, std::size_t nb, float* da, float* db,
                              std::size_t rows) {
    ops::concat_backward(dy, na, nb, da, db, rows, L);
  }
  static void quat_normalize_forward(const float* q, float* y, std::size_t rows) {
    ops::quat_normalize_forward(q, y, rows, L);
  }
  static void quat_normalize_backward(const float* q, const float* dy, float* dq,
                                      std::size_t rows) {
    ops::quat_normalize_backward(q, dy, dq, rows, L);
  }

  static constexpr KernelTable table{
      conv3x3_prefers_channels_last,
      conv3x3_scratch_floats,
      conv3x3_forward,
      conv3x3_backward_scratch_floats,
      conv3x3_backward,
      conv3x3_scratch_floats,
      conv3x3_relu_maxpool_forward,
      conv3x3_relu_maxpool_backward_scratch_floats,
      conv3x3_relu_maxpool_backward,
      linear_forward,
      linear_backward,
      lstm_forward,
      lstm_backward_inputs_scratch_floats,
      lstm_backward,
      lstm_backward_weights,
      relu_forward,
      relu_backward,
      maxpool_forward,
      maxpool_backward,
      concat_forward,
      concat_backward,
      quat_normalize_forward,
      quat_normalize_backward,
  };
};

}  // namespace

const KernelTable& kernel_table(simd::Level level, bool reference) {
  if (reference) {
    return kReference;
  }
  return simd::with_level(level, [](auto l) -> const KernelTable& { return Simd<l.value>::table; });
}

}  // namespace dvs::engine::ops
