#pragma once

// Kernel families compiled once per instruction set (the *.kernel.cpp files). Each family is a
// class template over the level whose static members are defined, by explicit specialization,
// in the kernel source compiled for that level. Only plain aggregates and raw pointers cross
// this boundary: kernel sources define nothing shared with ordinary sources (see arch.hpp).

#include <cstddef>
#include <cstdint>

#include "dvs/engine/simd/level.hpp"

namespace dvs::engine::kernels {

// One image of a 3x3 convolution over a zero-bordered input. The padded image is [cin][h+2][ps]
// with the image at row 1, column 1 and zeros elsewhere (ps >= w + 66, so any strip may
// over-read); xpad holds its padded rows [row0, row0 + rows) of every channel, [cin][rows][ps].
struct ConvImage {
  const float* xpad;
  int ps;
  int cin, cout, h, w;
  const float* weight;  // [cout][cin][3][3]
  const float* bias;    // [cout] or null
  float* rowbuf;        // kConvRowBufRows * ps floats
  int row0 = 0;
  int rows = 0;
  // The image itself ([cin][h][w], no border), or null. Where set, the strips away from the
  // left and right edge read it directly, and xpad need only hold the kConvMaxStripFloats + 2
  // padded columns at either side of each row (the edge strips read those).
  const float* x = nullptr;
  // Image rows that a later call will read ([cin][h][w] planes from `prefetch`, `prefetch_rows`
  // rows each), or null: forward_pool prefetches them into L2 a part after each row it
  // computes, so the next band's rows arrive while this band computes.
  const float* prefetch = nullptr;
  int prefetch_rows = 0;
};
// Output columns of one strip of the direct kernels, at most (kMaxStrip vectors of 16 lanes).
inline constexpr int kConvMaxStripFloats = 48;
// Rows of row buffer the kernels may use (channel block x pool window, plus two for pooling).
inline constexpr int kConvMaxBlock = 8;
inline constexpr int kConvMaxPool = 16;
inline constexpr int kConvRowBufRows = kConvMaxBlock * kConvMaxPool + 2;
inline constexpr int kConvChannelBlock = 32;

template <simd::Level L>
struct Conv {
  // y [cout][h][w]: y = conv (+ bias), then ReLU if relu; y += that instead if accumulate.
  static void forward(const ConvImage& a, float* y, bool relu, bool accumulate);
  // Pooled rows [py0, py1) of y [cout][h/k][w/k] = max-pool_k(ReLU(conv)), argmax nullable.
  static void forward_pool(const ConvImage& a, int k, int py0, int py1, float* y,
                           std::uint8_t* argmax);
  // Small images: output channels in the vector lanes. wcl is [cin][9][coutp] followed by the
  // bias [coutp] (coutp = cout rounded up to kConvChannelBlock, zero-padded). Computes the
  // pixels [0, out_h) x [0, out_w) into out [out_h * out_w][coutp] (bias added, no activation).
  // Reads x, the image zero-bordered with the compact stride w + 2: [cin][h+2][w+2]; a.xpad
  // is not used.
  static void forward_channels_last(const ConvImage& a, const float* x, const float* wcl, int coutp,
                                    int out_h, int out_w, float* out);
  // dweight [cout][cin][9] += correlation of dypad and xpad; dbias += sums of dy. dypad has the
  // layout of xpad with cout channels.
  static void weight_grad(const float* xpad, const float* dypad, int ps, int cin, int cout, int h,
                          int w, float* dweight, float* dbias);
  // Sparse backward of one output channel (ops::conv3x3_relu_maxpool_backward): `count` pixels
  // with gradients g[i], whose 3x3 neighbourhoods start at offset at[i] of every channel plane
  // ([cin][plane], row stride cps; each neighbourhood has a 4th column inside the plane).
  // acc [cin][3][4] += g * x rows; dx += g * wrows ([cin][3][4], the 4th of each row zero).
  static void sparse_weight_grad(int cin, std::size_t plane, int cps, const float* xp,
                                 const std::uint32_t* at, const float* g, int count, float* acc);
  // Four input channels (the first conv's flow): rows [r0, r0 + rows) of x [4][h][w] as
  // dst [rows][w][4], so that the 4-column row of a neighbourhood holds every channel in 16
  // consecutive floats; then sparse_weight_grad from that copy, the neighbourhood of winner i
  // starting at float 4 * (at[i] - base) (base = r0 * w, row stride 4 * w). Same products in
  // the same order as sparse_weight_grad: the same acc, bit for bit.
  static void pack_rows_channels_last4(const float* x, int h, int w, int r0, int rows, float* dst);
  static void sparse_weight_grad_cl4(const float* xcl, int w, std::uint32_t base,
                                     const std::uint32_t* at, const float* g, int count,
                                     float* acc);
  static void sparse_input_grad(int cin, std::size_t plane, int cps, float* dx,
                                const std::uint32_t* at, const float* g, int count,
                                const float* wrows);
  // Eight input channels: x rows [r0, r0 + rows) as dst [rows][w][8] (a neighbourhood row is
  // 32 consecutive floats), and back: x rows += src. sparse_weight_grad_cl8 is
  // sparse_weight_grad_cl4 for that copy (bit for bit sparse_weight_grad's acc again);
  // sparse_input_grad_cl8 is sparse_input_grad into dxcl of that layout, with wcl [3][4][8]
  // (row, column, channel; the 4th column zero).
  static void pack_rows_channels_last8(const float* x, int h, int w, int r0, int rows, float* dst);
  static void unpack_add_rows_channels_last8(const float* src, int h, int w, int r0, int rows,
                                             float* x);
  static void sparse_weight_grad_cl8(const float* xcl, int w, std::uint32_t base,
                                     const std::uint32_t* at, const float* g, int count,
                                     float* acc);
  static void sparse_input_grad_cl8(float* dxcl, int w, std::uint32_t base, const std::uint32_t* at,
                                    const float* g, int count, const float* wcl);
  // The list of one pooled row's live windows [lo, hi) of one output channel (all of them away
  // from the border): in order of ox, for each window with y[ox] > 0 and dy[ox] != 0, at[] =
  // corner + ox * k + wo[argmax[ox]] (wo: the winner's offset from its window's corner, per
  // argmax value) and g[] = dy[ox]; *bsum += their sum. Returns the count. May write up to
  // kConvListSlack entries past it.
  static int winner_list(const float* y, const float* dy, const std::uint8_t* argmax, int lo,
                         int hi, int k, std::uint32_t corner, const std::int32_t* wo,
                         std::uint32_t* at, float* g, float* bsum);
};
inline constexpr int kConvListSlack = 16;

template <simd::Level L>
struct Pool {
  static void forward(int planes, int h, int w, int k, const float* x, float* y,
                      std::uint8_t* argmax);
  // dx += dy scattered to each window's argmax (bit-identical to the reference scatter).
  static void backward(int planes, int h, int w, int k, const float* dy, const std::uint8_t* argmax,
                       float* dx);
};

template <simd::Level L>
struct Elementwise {
  static void relu_forward(const float* x, float* y, std::size_t n);
  static void relu_backward(const float* y, const float* dy, float* dx, std::size_t n);
  static void copy(const float* src, float* dst, std::size_t n);
  static void add(const float* src, float* dst, std::size_t n);  // dst += src
  // Quaternion rows [rows][4]; see dvs/engine/ops/elementwise.hpp. Float arithmetic (the
  // reference uses double), vectorized across rows.
  static void quat_normalize_forward(const float* q, float* y, std::size_t rows);
  static void quat_normalize_backward(const float* q, const float* dy, float* dq, std::size_t rows);
};

template <simd::Level L>
struct Linear {
  static void forward(int n, int in, int out, const float* x, const float* weight,
                      const float* bias, float* y, bool relu);
  static void backward(int n, int in, int out, const float* x, const float* weight, const float* dy,
                       float* dx, float* dweight, float* dbias);
};

template <simd::Level L>
struct Lstm {
  // Packed layout: see dvs/engine/ops/lstm.hpp. panels = ceil(hidden / 16).
  static void forward(int n, int in, int hidden, const float* w_ih_packed, const float* w_hh_packed,
                      const float* bias_packed, const float* x, const float* h, const float* c,
                      float* h_out, float* c_out, float* gates);
  // lstm_gate_gradients (kernels.hpp, below) in registers; dgates may be `gates` (in place).
  static void gate_gradients(int n, int hidden, const float* c, const float* gates,
                             const float* c_out, const float* dh_out, const float* dc_out,
                             float* dc, float* dgates);
  // dx [n][in] += dgates [n][4*hidden] W_ih, reading W_ih in the forward's packed layout (one
  // pass over it per row: for small n, just after the forward read it). `acc`: n * in *
  // kLstmInputGradLanes floats, the per-lane partial sums of every dx.
  static void input_grad_packed(int n, int in, int hidden, const float* w_ih_packed,
                                const float* dgates, float* dx, float* acc);
};
inline constexpr int kLstmInputGradLanes = 16;

// Tail columns of B that a Gemm call packs (zero-padded to a whole vector) in its scratch.
inline constexpr int kGemmMaxLanes = 16;

template <simd::Level L>
struct Gemm {
  // C[i][j] += (or =, without `accumulate`) sum_k A(i, k) B[k][j] for i < m, j < n, k < depth,
  // with A(i, k) =
  // a[i * a_row + k * a_col] (a_col = 1: A row-major; a_row = 1: A stored transposed, as the
  // gate gradients are for a weight gradient) and B row-major with stride ldb. Register tiles of
  // C are accumulated over the whole depth; B's last partial vector of columns is packed into
  // `scratch` (depth * kGemmMaxLanes floats), so no row is read past column n.
  static void product(int m, int n, int depth, const float* a, std::size_t a_row, std::size_t a_col,
                      const float* b, std::size_t ldb, float* c, std::size_t ldc, float* scratch,
                      bool accumulate);
};

}  // namespace dvs::engine::kernels

namespace dvs::engine::ops {
// Shared by both LSTM backward paths: gate pre-activation gradients into dgates [n][4H], and
// dc += dc_total * f.
struct LstmShape;
void lstm_gate_gradients(const LstmShape& s, const float* c, const float* gates, const float* c_out,
                         const float* dh_out, const float* dc_out, float* dc, float* dgates);
}  // namespace dvs::engine::ops
