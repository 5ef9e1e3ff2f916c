#include <cmath>

#include "dvs/engine/ops/linear.hpp"
#include "dvs/engine/ops/lstm.hpp"
#include "kernels.hpp"

namespace dvs::engine::ops {
namespace {
float sigmoid(float v) {
  return 1.0f / (1.0f + std::exp(-v));
}
}  // namespace

void lstm_forward_reference(const LstmShape& s, const float* x, const float* h, const float* c,
                            const float* w_ih, const float* w_hh, const float* b_ih,
                            const float* b_hh, float* h_out, float* c_out, float* gates) {
  const int H = s.hidden;
  for (int n = 0; n < s.n; ++n) {
    const float* xn = x + std::size_t(n) * s.in;
    const float* hn = h + std::size_t(n) * H;
    for (int u = 0; u < H; ++u) {
      float pre[4];
      for (int g = 0; g < 4; ++g) {
        const int row = g * H + u;
        float sum = b_ih[row] + b_hh[row];
        for (int k = 0; k < s.in; ++k) {
          sum += w_ih[std::size_t(row) * s.in + k] * xn[k];
        }
        for (int k = 0; k < H; ++k) {
          sum += w_hh[std::size_t(row) * H + k] * hn[k];
        }
        pre[g] = sum;
      }
      const float i = sigmoid(pre[0]), f = sigmoid(pre[1]), gg = std::tanh(pre[2]),
                  o = sigmoid(pre[3]);
      const std::size_t idx = std::size_t(n) * H + u;
      const float cn = f * c[idx] + i * gg;
      c_out[idx] = cn;
      h_out[idx] = o * std::tanh(cn);
      if (gates) {
        float* gn = gates + std::size_t(n) * 4 * H;
        gn[u] = i;
        gn[H + u] = f;
        gn[2 * H + u] = gg;
        gn[3 * H + u] = o;
      }
    }
  }
}

// The gradient of the gate pre-activations, [n][4H] into `dgates`; shared by both backward paths.
void lstm_gate_gradients(const LstmShape& s, const float* c, const float* gates, const float* c_out,
                         const float* dh_out, const float* dc_out, float* dc, float* dgates) {
  const int H = s.hidden;
  for (int n = 0; n < s.n; ++n) {
    const float* gn = gates + std::size_t(n) * 4 * H;
    float* dg = dgates + std::size_t(n) * 4 * H;
    for (int u = 0; u < H; ++u) {
      const std::size_t idx = std::size_t(n) * H + u;
      const float i = gn[u], f = gn[H + u], g = gn[2 * H + u], o = gn[3 * H + u];
      const float tc = std::tanh(c_out[idx]);
      const float dh = dh_out ? dh_out[idx] : 0.0f;
      const float dcn = (dc_out ? dc_out[idx] : 0.0f) + dh * o * (1.0f - tc * tc);
      dg[u] = dcn * g * i * (1.0f - i);
      dg[H + u] = dcn * c[idx] * f * (1.0f - f);
      dg[2 * H + u] = dcn * i * (1.0f - g * g);
      dg[3 * H + u] = dh * tc * o * (1.0f - o);
      if (dc) {
        dc[idx] += dcn * f;
      }
    }
  }
}

void lstm_backward_reference(const LstmShape& s, const float* x, const float* h, const float* c,
                             const float* w_ih, const float* w_hh, const float* gates,
                             const float* c_out, const float* dh_out, const float* dc_out,
                             float* dx, float* dh, float* dc, float* dw_ih, float* dw_hh,
                             float* db_ih, float* db_hh, float* scratch) {
  lstm_gate_gradients(s, c, gates, c_out, dh_out, dc_out, dc, scratch);
  const LinearShape in{s.n, s.in, 4 * s.hidden};
  const LinearShape hid{s.n, s.hidden, 4 * s.hidden};
  linear_backward_reference(in, x, w_ih, scratch, dx, dw_ih, db_ih);
  linear_backward_reference(hid, h, w_hh, scratch, dh, dw_hh, db_hh);
}

}  // namespace dvs::engine::ops
