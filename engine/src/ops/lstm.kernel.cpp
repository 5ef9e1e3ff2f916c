// Compiled once per instruction set by dvs_add_simd_kernels (see arch.hpp for the rules).
#include "dvs/engine/simd/arch.hpp"
#include "kernels.hpp"

namespace dvs::engine::kernels {
namespace {
using namespace dvs::simd::this_arch;
constexpr int V = static_cast<int>(kFloatLanes);
constexpr int kUnits = 16;          // hidden units per panel (dvs::engine::ops::kLstmPanelUnits)
constexpr int kPanel = 4 * kUnits;  // floats per input in a panel
constexpr int kNV = kPanel / V;     // vectors per panel row
// Batch rows per pass over a panel: as many as the register file holds.
#if defined(DVS_SIMD_ARCH_avx512)
constexpr int kRows = 4;
#elif defined(DVS_SIMD_ARCH_neon64)
constexpr int kRows = 1;
#else
constexpr int kRows = 1;
#endif

FloatBatch sigmoid(FloatBatch v) {
  return FloatBatch(1.0f) / (FloatBatch(1.0f) + xsimd::exp(-v));
}

// Sums of one panel for R batch rows: pre[r][0..64) = bias + W_ih x_r + W_hh h_r.
template <int R>
void panel_sums(int in, int hidden, const float* wi, const float* wh, const float* bias,
                const float* x, const float* h, float (*pre)[kPanel]) {
  FloatBatch acc[R][kNV];
  for (int j = 0; j < kNV; ++j) {
    const FloatBatch b = FloatBatch::load_unaligned(bias + j * V);
    for (int r = 0; r < R; ++r) {
      acc[r][j] = b;
    }
  }
  for (int k = 0; k < in; ++k) {
    const float* w = wi + std::size_t(k) * kPanel;
    for (int r = 0; r < R; ++r) {
      const FloatBatch xv(x[std::size_t(r) * in + k]);
      for (int j = 0; j < kNV; ++j) {
        acc[r][j] = xsimd::fma(FloatBatch::load_unaligned(w + j * V), xv, acc[r][j]);
      }
    }
  }
  for (int k = 0; k < hidden; ++k) {
    const float* w = wh + std::size_t(k) * kPanel;
    for (int r = 0; r < R; ++r) {
      const FloatBatch hv(h[std::size_t(r) * hidden + k]);
      for (int j = 0; j < kNV; ++j) {
        acc[r][j] = xsimd::fma(FloatBatch::load_unaligned(w + j * V), hv, acc[r][j]);
      }
    }
  }
  for (int r = 0; r < R; ++r) {
    for (int j = 0; j < kNV; ++j) {
      acc[r][j].store_unaligned(pre[r] + j * V);
    }
  }
}

// Activations and the state update of one panel for one batch row.
void panel_update(const float* pre, int u0, int units, int hidden, const float* c, float* h_out,
                  float* c_out, float* gates) {
  alignas(64) float cin[kUnits];
  alignas(64) float act[kPanel];
  alignas(64) float cn[kUnits];
  alignas(64) float hn[kUnits];
  for (int u = 0; u < kUnits; ++u) {
    cin[u] = u < units ? c[u0 + u] : 0.0f;
  }
  for (int u = 0; u < kUnits; u += V) {
    const FloatBatch i = sigmoid(FloatBatch::load_unaligned(pre + u));
    const FloatBatch f = sigmoid(FloatBatch::load_unaligned(pre + kUnits + u));
    const FloatBatch g = xsimd::tanh(FloatBatch::load_unaligned(pre + 2 * kUnits + u));
    const FloatBatch o = sigmoid(FloatBatch::load_unaligned(pre + 3 * kUnits + u));
    const FloatBatch cv = xsimd::fma(f, FloatBatch::load_aligned(cin + u), i * g);
    cv.store_aligned(cn + u);
    (o * xsimd::tanh(cv)).store_aligned(hn + u);
    i.store_aligned(act + u);
    f.store_aligned(act + kUnits + u);
    g.store_aligned(act + 2 * kUnits + u);
    o.store_aligned(act + 3 * kUnits + u);
  }
  for (int u = 0; u < units; ++u) {
    c_out[u0 + u] = cn[u];
    h_out[u0 + u] = hn[u];
  }
  if (gates) {
    for (int g = 0; g < 4; ++g) {
      for (int u = 0; u < units; ++u) {
        gates[g * hidden + u0 + u] = act[g * kUnits + u];
      }
    }
  }
}

}  // namespace

template <>
void Lstm<kLevel>::forward(int n, int in, int hidden, const float* w_ih_packed,
                           const float* w_hh_packed, const float* bias_packed, const float* x,
                           const float* h, const float* c, float* h_out, float* c_out,
                           float* gates) {
  const int panels = (hidden + kUnits - 1) / kUnits;
  alignas(64) float pre[kRows][kPanel];
  for (int p = 0; p < panels; ++p) {
    const float* wi = w_ih_packed + std::size_t(p) * in * kPanel;
    const float* wh = w_hh_packed + std::size_t(p) * hidden * kPanel;
    const float* bias = bias_packed + std::size_t(p) * kPanel;
    const int u0 = p * kUnits;
    const int units = (hidden - u0) < kUnits ? (hidden - u0) : kUnits;
    int b = 0;
    for (; b + kRows <= n; b += kRows) {
      panel_sums<kRows>(in, hidden, wi, wh, bias, x + std::size_t(b) * in,
                        h + std::size_t(b) * hidden, pre);
      for (int r = 0; r < kRows; ++r) {
        const std::size_t row = std::size_t(b + r);
        panel_update(pre[r], u0, units, hidden, c + row * hidden, h_out + row * hidden,
                     c_out + row * hidden, gates ? gates + row * 4 * hidden : nullptr);
      }
    }
    for (; b < n; ++b) {
      panel_sums<1>(in, hidden, wi, wh, bias, x + std::size_t(b) * in, h + std::size_t(b) * hidden,
                    pre);
      const std::size_t row = std::size_t(b);
      panel_update(pre[0], u0, units, hidden, c + row * hidden, h_out + row * hidden,
                   c_out + row * hidden, gates ? gates + row * 4 * hidden : nullptr);
    }
  }
}

namespace {
// The gate pre-activation gradients of V units (see lstm_gate_gradients); returns dc_total * f.
struct GateGrads {
  FloatBatch di, df, dg, do_, dc_prev;
};
GateGrads gate_grads(FloatBatch i, FloatBatch f, FloatBatch g, FloatBatch o, FloatBatch c,
                     FloatBatch c_out, FloatBatch dh, FloatBatch dc_out) {
  const FloatBatch one(1.0f);
  const FloatBatch tc = xsimd::tanh(c_out);
  const FloatBatch dcn = xsimd::fma(dh * o, one - tc * tc, dc_out);
  return {dcn * g * (i * (one - i)), dcn * c * (f * (one - f)), dcn * i * (one - g * g),
          dh * tc * (o * (one - o)), dcn * f};
}
}  // namespace

template <>
void Lstm<kLevel>::gate_gradients(int n, int hidden, const float* c, const float* gates,
                                  const float* c_out, const float* dh_out, const float* dc_out,
                                  float* dc, float* dgates) {
  const std::size_t H = std::size_t(hidden);
  const FloatBatch zero(0.0f);
  for (int r = 0; r < n; ++r) {
    const std::size_t row = std::size_t(r) * H;
    const float* gn = gates + 4 * row;
    float* dg = dgates + 4 * row;
    std::size_t u = 0;
    for (; u + V <= H; u += V) {
      const GateGrads d = gate_grads(
          FloatBatch::load_unaligned(gn + u), FloatBatch::load_unaligned(gn + H + u),
          FloatBatch::load_unaligned(gn + 2 * H + u), FloatBatch::load_unaligned(gn + 3 * H + u),
          FloatBatch::load_unaligned(c + row + u), FloatBatch::load_unaligned(c_out + row + u),
          dh_out ? FloatBatch::load_unaligned(dh_out + row + u) : zero,
          dc_out ? FloatBatch::load_unaligned(dc_out + row + u) : zero);
      d.di.store_unaligned(dg + u);
      d.df.store_unaligned(dg + H + u);
      d.dg.store_unaligned(dg + 2 * H + u);
      d.do_.store_unaligned(dg + 3 * H + u);
      if (dc) {
        (FloatBatch::load_unaligned(dc + row + u) + d.dc_prev).store_unaligned(dc + row + u);
      }
    }
    if (u < H) {  // the last units through zero-padded lanes
      const std::size_t rem = H - u;
      alignas(64) float in[8][kUnits] = {};
      for (std::size_t l = 0; l < rem; ++l) {
        for (std::size_t q = 0; q < 4; ++q) {
          in[q][l] = gn[q * H + u + l];
        }
        in[4][l] = c[row + u + l];
        in[5][l] = c_out[row + u + l];
        in[6][l] = dh_out ? dh_out[row + u + l] : 0.0f;
        in[7][l] = dc_out ? dc_out[row + u + l] : 0.0f;
      }
      const GateGrads d =
          gate_grads(FloatBatch::load_aligned(in[0]), FloatBatch::load_aligned(in[1]),
                     FloatBatch::load_aligned(in[2]), FloatBatch::load_aligned(in[3]),
                     FloatBatch::load_aligned(in[4]), FloatBatch::load_aligned(in[5]),
                     FloatBatch::load_aligned(in[6]), FloatBatch::load_aligned(in[7]));
      alignas(64) float out[5][kUnits];
      d.di.store_aligned(out[0]);
      d.df.store_aligned(out[1]);
      d.dg.store_aligned(out[2]);
      d.do_.store_aligned(out[3]);
      d.dc_prev.store_aligned(out[4]);
      for (std::size_t l = 0; l < rem; ++l) {
        for (std::size_t q = 0; q < 4; ++q) {
          dg[q * H + u + l] = out[q][l];
        }
        if (dc) {
          dc[row + u + l] += out[4][l];
        }
      }
    }
  }
}

template <>
void Lstm<kLevel>::input_grad_packed(int n, int in, int hidden, const float* w_ih_packed,
                                     const float* dgates, float* dx, float* acc) {
  static_assert(V <= kLstmInputGradLanes);
  const std::size_t H = std::size_t(hidden), G = 4 * H;
  const int panels = (hidden + kUnits - 1) / kUnits;
  const FloatBatch zero(0.0f);
  for (std::size_t i = 0; i < std::size_t(n) * in; ++i) {
    zero.store_unaligned(acc + i * V);
  }
  for (int p = 0; p < panels; ++p) {
    const int u0 = p * kUnits;
    const int units = (hidden - u0) < kUnits ? (hidden - u0) : kUnits;
    const float* w = w_ih_packed + std::size_t(p) * in * kPanel;
    for (int r = 0; r < n; ++r) {
      // This panel's gate gradients in the packed order (i, f, g, o of its units; zero past
      // hidden, where the packed weights are zero too).
      alignas(64) float dgp[kPanel];
      for (int g = 0; g < 4; ++g) {
        for (int u = 0; u < kUnits; ++u) {
          dgp[g * kUnits + u] = u < units ? dgates[std::size_t(r) * G + g * H + u0 + u] : 0.0f;
        }
      }
      FloatBatch d[kNV];
      for (int j = 0; j < kNV; ++j) {
        d[j] = FloatBatch::load_aligned(dgp + j * V);
      }
      float* a = acc + std::size_t(r) * in * V;
      for (int k = 0; k < in; ++k) {
        const float* wk = w + std::size_t(k) * kPanel;
        FloatBatch sum = FloatBatch::load_unaligned(a + std::size_t(k) * V);
        for (int j = 0; j < kNV; ++j) {
          sum = xsimd::fma(d[j], FloatBatch::load_unaligned(wk + j * V), sum);
        }
        sum.store_unaligned(a + std::size_t(k) * V);
      }
    }
  }
  for (std::size_t i = 0; i < std::size_t(n) * in; ++i) {
    dx[i] += xsimd::hadd(FloatBatch::load_unaligned(acc + i * V));
  }
}

}  // namespace dvs::engine::kernels
