#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "dvs/engine/ops/gemm.hpp"
#include "dvs/engine/ops/lstm.hpp"
#include "dvs/engine/simd/dispatch.hpp"
#include "fault.hpp"
#include "kernels.hpp"

namespace dvs::engine::ops {
namespace {
constexpr int kPanel = 4 * kLstmPanelUnits;
int panels(int hidden) {
  return (hidden + kLstmPanelUnits - 1) / kLstmPanelUnits;
}

// Canonical [4H][in] -> panels [p][k][gate][unit] (zeros for units past hidden).
void pack_matrix(const float* w, int rows_in, int hidden, float* out) {
  for (int p = 0; p < panels(hidden); ++p) {
    for (int k = 0; k < rows_in; ++k) {
      float* dst = out + (std::size_t(p) * rows_in + k) * kPanel;
      for (int g = 0; g < 4; ++g) {
        for (int u = 0; u < kLstmPanelUnits; ++u) {
          const int unit = p * kLstmPanelUnits + u;
          dst[g * kLstmPanelUnits + u] =
              unit < hidden ? w[(std::size_t(g) * hidden + unit) * rows_in + k] : 0.0f;
        }
      }
    }
  }
}
}  // namespace

LstmPacked lstm_pack(const LstmShape& s, const float* w_ih, const float* w_hh, const float* b_ih,
                     const float* b_hh) {
  LstmPacked p;
  p.shape = s;
  const std::size_t np = std::size_t(panels(s.hidden));
  p.w_ih = aligned_alloc_floats(np * s.in * kPanel);
  p.w_hh = aligned_alloc_floats(np * s.hidden * kPanel);
  p.bias = aligned_alloc_floats(np * kPanel);
  lstm_repack(p, w_ih, w_hh, b_ih, b_hh);
  return p;
}

void lstm_repack(LstmPacked& p, const float* w_ih, const float* w_hh, const float* b_ih,
                 const float* b_hh) {
  const LstmShape& s = p.shape;
  pack_matrix(w_ih, s.in, s.hidden, p.w_ih.get());
  pack_matrix(w_hh, s.hidden, s.hidden, p.w_hh.get());
  for (int q = 0; q < panels(s.hidden); ++q) {
    for (int g = 0; g < 4; ++g) {
      for (int u = 0; u < kLstmPanelUnits; ++u) {
        const int unit = q * kLstmPanelUnits + u;
        const std::size_t row = std::size_t(g) * s.hidden + unit;
        p.bias[std::size_t(q) * kPanel + g * kLstmPanelUnits + u] =
            unit < s.hidden ? b_ih[row] + b_hh[row] : 0.0f;
      }
    }
  }
}

void lstm_forward(const LstmShape& s, const LstmPacked& p, const float* x, const float* h,
                  const float* c, float* h_out, float* c_out, float* gates, simd::Level level) {
  if (p.shape.in != s.in || p.shape.hidden != s.hidden) {
    throw std::invalid_argument("lstm_forward: packed weights are for another shape");
  }
  simd::with_level(level, [&](auto l) {
    kernels::Lstm<l.value>::forward(s.n, s.in, s.hidden, p.w_ih.get(), p.w_hh.get(), p.bias.get(),
                                    x, h, c, h_out, c_out, gates);
  });
}

namespace {
// Batches of at most this many rows take dx from the packed W_ih (see lstm_backward_inputs).
constexpr int kPackedInputGradRows = 2;
}  // namespace

std::size_t lstm_backward_inputs_scratch_floats(const LstmShape& s) {
  const std::size_t gemm =
      gemm_scratch_floats(GemmShape{s.n, std::max(s.in, s.hidden), 4 * s.hidden});
  const std::size_t packed =
      s.n <= kPackedInputGradRows ? std::size_t(s.n) * s.in * kernels::kLstmInputGradLanes : 0;
  return std::max(gemm, packed);
}

void lstm_backward_inputs(const LstmShape& s, const float* w_ih, const float* w_hh,
                          const LstmPacked* packed, const float* c, float* gates,
                          const float* c_out, const float* dh_out, const float* dc_out, float* dx,
                          float* dh, float* dc, float* scratch, simd::Level level) {
  const std::size_t G = 4 * std::size_t(s.hidden);
  simd::with_level(level, [&](auto l) {
    kernels::Lstm<l.value>::gate_gradients(s.n, s.hidden, c, gates, c_out, dh_out, dc_out, dc,
                                           gates);
  });
  fault::negate_if("lstm_gate_gradients", gates, std::size_t(s.n) * G);
  if (dx && packed != nullptr && s.n <= kPackedInputGradRows) {
    // A small batch's dx is one pass over W_ih, bound by reading it: the packed copy the forward
    // has just read is in cache, the canonical one is not.
    if (packed->shape.in != s.in || packed->shape.hidden != s.hidden) {
      throw std::invalid_argument("lstm_backward_inputs: packed weights are for another shape");
    }
    simd::with_level(level, [&](auto l) {
      kernels::Lstm<l.value>::input_grad_packed(s.n, s.in, s.hidden, packed->w_ih.get(), gates, dx,
                                                scratch);
    });
  } else if (dx) {
    gemm_accumulate(GemmShape{s.n, s.in, 4 * s.hidden}, gates, G, 1, w_ih, std::size_t(s.in), dx,
                    std::size_t(s.in), scratch, level);
  }
  if (dh) {
    gemm_accumulate(GemmShape{s.n, s.hidden, 4 * s.hidden}, gates, G, 1, w_hh,
                    std::size_t(s.hidden), dh, std::size_t(s.hidden), scratch, level);
  }
}

std::size_t lstm_backward_weights_scratch_floats(const LstmShape& s) {
  return gemm_scratch_floats(GemmShape{4 * s.hidden, std::max(s.in, s.hidden), s.n});
}

void lstm_backward_weights(const LstmShape& s, const float* dgates, const float* x, const float* h,
                           float* dw_ih, float* dw_hh, float* db_ih, float* db_hh, float* scratch,
                           simd::Level level, bool store_dw_ih, bool store_dw_hh) {
  const std::size_t G = 4 * std::size_t(s.hidden);
  if (dw_ih) {
    (store_dw_ih ? gemm_store : gemm_accumulate)(GemmShape{4 * s.hidden, s.in, s.n}, dgates, 1, G,
                                                 x, std::size_t(s.in), dw_ih, std::size_t(s.in),
                                                 scratch, level);
    fault::negate_if("lstm_weights", dw_ih, G * std::size_t(s.in));
  }
  if (dw_hh) {
    (store_dw_hh ? gemm_store : gemm_accumulate)(GemmShape{4 * s.hidden, s.hidden, s.n}, dgates, 1,
                                                 G, h, std::size_t(s.hidden), dw_hh,
                                                 std::size_t(s.hidden), scratch, level);
  }
  if (db_ih || db_hh) {
    for (int r = 0; r < s.n; ++r) {
      const float* dg = dgates + std::size_t(r) * G;
      for (std::size_t j = 0; j < G; ++j) {
        if (db_ih) {
          db_ih[j] += dg[j];
        }
        if (db_hh) {
          db_hh[j] += dg[j];
        }
      }
    }
  }
}

std::size_t lstm_backward_scratch_floats(const LstmShape& s) {
  return std::size_t(s.n) * 4 * s.hidden +
         std::max(lstm_backward_inputs_scratch_floats(s), lstm_backward_weights_scratch_floats(s));
}

void lstm_backward(const LstmShape& s, const float* x, const float* h, const float* c,
                   const float* w_ih, const float* w_hh, const float* gates, const float* c_out,
                   const float* dh_out, const float* dc_out, float* dx, float* dh, float* dc,
                   float* dw_ih, float* dw_hh, float* db_ih, float* db_hh, float* scratch,
                   simd::Level level) {
  const std::size_t ng = std::size_t(s.n) * 4 * s.hidden;
  float* dgates = scratch;
  std::memcpy(dgates, gates, ng * sizeof(float));
  lstm_backward_inputs(s, w_ih, w_hh, nullptr, c, dgates, c_out, dh_out, dc_out, dx, dh, dc,
                       scratch + ng, level);
  lstm_backward_weights(s, dgates, x, h, dw_ih, dw_hh, db_ih, db_hh, scratch + ng, level);
}

}  // namespace dvs::engine::ops
