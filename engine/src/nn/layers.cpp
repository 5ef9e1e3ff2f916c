#include "dvs/engine/nn/layers.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "../ops/kernel_table.hpp"
#include "dvs/engine/ops/conv.hpp"
#include "dvs/engine/ops/elementwise.hpp"
#include "dvs/engine/ops/linear.hpp"
#include "dvs/engine/ops/pool.hpp"

// Each layer's forward, then the backward its tape node runs, as a pair: the backward reads
// what its forward saved, in the order the forward wrote it. Both call the tape's kernel table
// (ops/kernel_table.hpp), which holds the references or the SIMD kernels of one level.

namespace dvs::engine::nn {
namespace {

// The message is built only on failure: a shape check on every step must not allocate.
template <class Message>
void expect(bool ok, Message&& message) {
  if (!ok) {
    throw std::invalid_argument(message());
  }
}

bool needs_grad(const Tape& tape, Var v) {
  return tape.recording() && tape.requires_grad(v);
}

float* grad_if(Tape& tape, Var v) {
  return needs_grad(tape, v) ? tape.grad(v) : nullptr;
}

// Scratch of `floats` from the tape's temporary arena, or none: a backend that needs none takes
// nothing from the arena.
float* scratch_if(Tape& tape, std::size_t floats) {
  return floats ? tape.temp(floats) : nullptr;
}

bool any_requires_grad(const Tape& tape, std::initializer_list<Var> vars) {
  for (Var v : vars) {
    if (tape.requires_grad(v)) {
      return true;
    }
  }
  return false;
}

ops::Conv3x3Shape conv_shape(const Tape& tape, Var x, const Conv3x3& layer) {
  const Shape& s = tape.shape(x);
  expect(s.rank == 4 && s[1] == layer.cin, [&] {
    return layer.weight.name + ": expected input [n][" + std::to_string(layer.cin) +
           "][h][w], got " + s.to_string();
  });
  return {static_cast<int>(s[0]), layer.cin, layer.cout, static_cast<int>(s[2]),
          static_cast<int>(s[3])};
}

// dy for a layer with an optional ReLU (iarg): only positive outputs pass the gradient.
float* masked_output_grad(Tape& tape, const TapeNode& node, std::size_t n) {
  const Var y{node.out[0]};
  const float* gy = tape.grad_or_null(y);
  float* dy = tape.temp(n);
  if (node.iarg) {
    std::memset(dy, 0, n * sizeof(float));
    ops::relu_backward_reference(tape.data(y), gy, dy, n);
  } else {
    std::memcpy(dy, gy, n * sizeof(float));
  }
  return dy;
}

void conv_backward(Tape& tape, const TapeNode& node);
void conv_pool_backward(Tape& tape, const TapeNode& node);
void linear_backward(Tape& tape, const TapeNode& node);
void lstm_backward(Tape& tape, const TapeNode& node);
void relu_backward_node(Tape& tape, const TapeNode& node);
void maxpool_backward_node(Tape& tape, const TapeNode& node);
void concat_backward_node(Tape& tape, const TapeNode& node);
void stack_rows_backward_node(Tape& tape, const TapeNode& node);
void normalize_backward_node(Tape& tape, const TapeNode& node);

}  // namespace

// ---- conv (+ ReLU) ---------------------------------------------------------------------------
Conv3x3::Conv3x3(std::string name, int cin_, int cout_)
    : cin(cin_),
      cout(cout_),
      weight(name + ".weight", Shape({cout_, cin_, 3, 3}, Layout::kNCHW)),
      bias(name + ".bias", Shape({cout_})) {}

void Conv3x3::init(Rng& rng) {
  xavier_uniform(weight.value, cin * 9, cout * 9, rng);
  bias.value.fill(0.0f);
  ++weight.version;
  ++bias.version;
}

const float* Conv3x3::channels_last(const ops::KernelTable& k, const ops::Conv3x3Shape& s) const {
  if (!k.conv3x3_prefers_channels_last(s)) {
    return nullptr;
  }
  const std::size_t need = ops::conv3x3_channels_last_floats(s);
  const std::uint64_t versions = weight.version + bias.version;
  if (need != packed_floats_) {  // first use (the size depends on cin and cout only)
    packed_ = aligned_alloc_floats(need);
    packed_floats_ = need;
    packed_versions_ = ~versions;
  }
  if (versions != packed_versions_) {
    ops::conv3x3_pack_channels_last(s, weight.value.data(), bias.value.data(), packed_.get());
    packed_versions_ = versions;
  }
  return packed_.get();
}

Var Conv3x3::forward(Tape& tape, Var x, bool relu) const {
  tape.begin_op();
  const ops::KernelTable& k = tape.kernels();
  const ops::Conv3x3Shape s = conv_shape(tape, x, *this);
  const Var y = tape.make(Shape::nchw(s.n, s.cout, s.h, s.w), true);
  float* scratch = scratch_if(tape, k.conv3x3_forward_scratch_floats(s));
  k.conv3x3_forward(s, tape.data(x), weight.value.data(), bias.value.data(), tape.mutable_data(y),
                    relu, scratch, channels_last(k, s));
  TapeNode node;
  node.backward = conv_backward;
  node.in[0] = x.id;
  node.out[0] = y.id;
  node.params[0] = &weight;
  node.params[1] = &bias;
  node.op = this;
  node.iarg = relu ? 1 : 0;
  tape.record(node);
  return y;
}

namespace {
void conv_backward(Tape& tape, const TapeNode& node) {
  const ops::KernelTable& k = tape.kernels();
  const auto& layer = *static_cast<const Conv3x3*>(node.op);
  const Var x{node.in[0]};
  const ops::Conv3x3Shape s = conv_shape(tape, x, layer);
  const float* dy = masked_output_grad(tape, node, s.out_numel());
  float* dx = grad_if(tape, x);
  float* scratch = scratch_if(tape, k.conv3x3_backward_scratch_floats(s));
  k.conv3x3_backward(s, tape.data(x), layer.weight.value.data(), dy, dx, layer.weight.grad().data(),
                     layer.bias.grad().data(), scratch);
}
}  // namespace

// ---- fused conv + ReLU + max-pool ------------------------------------------------------------
Var Conv3x3::forward_relu_pool(Tape& tape, Var x, int k) const {
  tape.begin_op();
  const ops::KernelTable& kt = tape.kernels();
  const ops::Conv3x3Shape s = conv_shape(tape, x, *this);
  expect(k >= 1 && k <= 16 && k <= s.h && k <= s.w, [&] {
    return weight.name + ": pool " + std::to_string(k) + " does not fit " +
           tape.shape(x).to_string();
  });
  const ops::MaxPoolShape ps{s.n * s.cout, s.h, s.w, k};
  const Var y = tape.make(Shape::nchw(s.n, s.cout, ps.out_h(), ps.out_w()), true);
  const std::size_t pooled = static_cast<std::size_t>(tape.shape(y).numel());
  std::uint8_t* argmax = tape.recording() ? tape.saved_as<std::uint8_t>(pooled) : nullptr;
  float* scratch = scratch_if(tape, kt.conv3x3_relu_maxpool_forward_scratch_floats(s));
  kt.conv3x3_relu_maxpool_forward(s, k, tape.data(x), weight.value.data(), bias.value.data(),
                                  tape.mutable_data(y), argmax, scratch, channels_last(kt, s));
  TapeNode node;
  node.backward = conv_pool_backward;
  node.in[0] = x.id;
  node.out[0] = y.id;
  node.params[0] = &weight;
  node.params[1] = &bias;
  node.op = this;
  node.saved = argmax;
  node.iarg = k;
  tape.record(node);
  return y;
}

namespace {
void conv_pool_backward(Tape& tape, const TapeNode& node) {
  const ops::KernelTable& kt = tape.kernels();
  const auto& layer = *static_cast<const Conv3x3*>(node.op);
  const Var x{node.in[0]}, y{node.out[0]};
  const ops::Conv3x3Shape s = conv_shape(tape, x, layer);
  const auto* argmax = static_cast<const std::uint8_t*>(node.saved);
  float* dx = grad_if(tape, x);  // null for the first conv: its input is the flow
  float* scratch = scratch_if(tape, kt.conv3x3_relu_maxpool_backward_scratch_floats(s));
  kt.conv3x3_relu_maxpool_backward(s, node.iarg, tape.data(x), layer.weight.value.data(),
                                   tape.data(y), tape.grad_or_null(y), argmax, dx,
                                   layer.weight.grad().data(), layer.bias.grad().data(), scratch);
}
}  // namespace

// ---- linear (+ ReLU) -------------------------------------------------------------------------
Linear::Linear(std::string name, int in_, int out_)
    : in(in_),
      out(out_),
      weight(name + ".weight", Shape({out_, in_})),
      bias(name + ".bias", Shape({out_})) {}

void Linear::init(Rng& rng) {
  xavier_uniform(weight.value, in, out, rng);
  bias.value.fill(0.0f);
  ++weight.version;
  ++bias.version;
}

Var Linear::forward(Tape& tape, Var x, bool relu) const {
  tape.begin_op();
  const Shape& xs = tape.shape(x);
  expect(xs.rank >= 1 && xs.numel() == xs[0] * in, [&] {
    return weight.name + ": expected input [n][" + std::to_string(in) + "], got " + xs.to_string();
  });
  const ops::LinearShape s{static_cast<int>(xs[0]), in, out};
  const Var y = tape.make(Shape::nc(s.n, out), true);
  tape.kernels().linear_forward(s, tape.data(x), weight.value.data(), bias.value.data(),
                                tape.mutable_data(y), relu);
  TapeNode node;
  node.backward = linear_backward;
  node.in[0] = x.id;
  node.out[0] = y.id;
  node.params[0] = &weight;
  node.params[1] = &bias;
  node.op = this;
  node.iarg = relu ? 1 : 0;
  tape.record(node);
  return y;
}

namespace {
void linear_backward(Tape& tape, const TapeNode& node) {
  const auto& layer = *static_cast<const Linear*>(node.op);
  const Var x{node.in[0]};
  const ops::LinearShape s{static_cast<int>(tape.shape(x)[0]), layer.in, layer.out};
  const float* dy = masked_output_grad(tape, node, std::size_t(s.n) * s.out);
  tape.kernels().linear_backward(s, tape.data(x), layer.weight.value.data(), dy, grad_if(tape, x),
                                 layer.weight.grad().data(), layer.bias.grad().data());
}
}  // namespace

// ---- LSTM cell -------------------------------------------------------------------------------
// The saved buffer: the gate activations [n][4H], then one float that a deferring backward sets
// to 1 once it has turned them into the gate gradients (kGatesReady), which the deferred weight
// gradient gathers over every step of the tape.
namespace {
constexpr float kGatesReady = 1.0f;
std::size_t lstm_saved_floats(int n, int hidden) {
  return std::size_t(n) * 4 * hidden + 1;
}
}  // namespace

LstmCell::LstmCell(std::string name, int in_, int hidden_)
    : in(in_),
      hidden(hidden_),
      w_ih(name + ".w_ih", Shape({4 * hidden_, in_})),
      w_hh(name + ".w_hh", Shape({4 * hidden_, hidden_})),
      b_ih(name + ".b_ih", Shape({4 * hidden_})),
      b_hh(name + ".b_hh", Shape({4 * hidden_})) {
  packed_ = ops::lstm_pack(ops::LstmShape{1, in, hidden}, w_ih.value.data(), w_hh.value.data(),
                           b_ih.value.data(), b_hh.value.data());
}

void LstmCell::init(Rng& rng) {
  const float bound = 1.0f / std::sqrt(static_cast<float>(hidden));
  for (Parameter* p : parameters()) {
    uniform(p->value, bound, rng);
    ++p->version;
  }
}

const ops::LstmPacked& LstmCell::packed() const {
  const std::uint64_t versions = w_ih.version + w_hh.version + b_ih.version + b_hh.version;
  if (versions != packed_versions_) {
    ops::lstm_repack(packed_, w_ih.value.data(), w_hh.value.data(), b_ih.value.data(),
                     b_hh.value.data());
    packed_versions_ = versions;
  }
  return packed_;
}

LstmCell::State LstmCell::forward(Tape& tape, Var x, State state) const {
  tape.begin_op();
  const Shape& xs = tape.shape(x);
  const int n = static_cast<int>(xs[0]);
  expect(xs.numel() == std::int64_t(n) * in, [&] {
    return w_ih.name + ": expected input [n][" + std::to_string(in) + "], got " + xs.to_string();
  });
  expect(tape.shape(state.h).numel() == std::int64_t(n) * hidden &&
             tape.shape(state.c).numel() == std::int64_t(n) * hidden,
         [&] {
           return w_ih.name + ": state must be [" + std::to_string(n) + "][" +
                  std::to_string(hidden) + "]";
         });
  const ops::LstmShape s{n, in, hidden};
  const State out{tape.make(Shape::nc(n, hidden), true), tape.make(Shape::nc(n, hidden), true)};
  float* gates = tape.recording() ? tape.saved(lstm_saved_floats(n, hidden)) : nullptr;
  if (gates) {
    gates[lstm_saved_floats(n, hidden) - 1] = 0.0f;  // not yet gate gradients
  }
  tape.kernels().lstm_forward(s, packed(), tape.data(x), tape.data(state.h), tape.data(state.c),
                              w_ih.value.data(), w_hh.value.data(), b_ih.value.data(),
                              b_hh.value.data(), tape.mutable_data(out.h), tape.mutable_data(out.c),
                              gates);
  TapeNode node;
  node.backward = lstm_backward;
  node.in[0] = x.id;
  node.in[1] = state.h.id;
  node.in[2] = state.c.id;
  node.out[0] = out.h.id;
  node.out[1] = out.c.id;
  node.params[0] = &w_ih;
  node.params[1] = &w_hh;
  node.params[2] = &b_ih;
  node.params[3] = &b_hh;
  node.op = this;
  node.saved = gates;
  tape.record(node);
  return out;
}

namespace {
void lstm_weight_gradients(Tape& tape, const void* key);

ops::LstmWeightGrads lstm_weight_grads(const void* cell) {
  const auto& l = *static_cast<const LstmCell*>(cell);
  return {l.w_ih.grad().data(), l.w_hh.grad().data(), l.b_ih.grad().data(), l.b_hh.grad().data()};
}

void lstm_backward(Tape& tape, const TapeNode& node) {
  const ops::KernelTable& k = tape.kernels();
  const auto& l = *static_cast<const LstmCell*>(node.op);
  const Var x{node.in[0]}, h{node.in[1]}, c{node.in[2]};
  const Var h_out{node.out[0]}, c_out{node.out[1]};
  const ops::LstmShape s{static_cast<int>(tape.shape(x)[0]), l.in, l.hidden};
  float* gates = static_cast<float*>(node.saved);
  ops::LstmBackwardArgs args{};
  args.dx = grad_if(tape, x);
  args.dh = grad_if(tape, h);
  args.dc = grad_if(tape, c);
  args.dh_out = tape.grad_or_null(h_out);
  args.dc_out = tape.grad_or_null(c_out);
  args.x = tape.data(x);
  args.h = tape.data(h);
  args.c = tape.data(c);
  args.c_out = tape.data(c_out);
  args.w_ih = l.w_ih.value.data();
  args.w_hh = l.w_hh.value.data();
  args.packed = &l.packed();
  args.gates = gates;
  args.weight_grads = lstm_weight_grads;
  args.cell = &l;
  float* scratch = tape.temp(k.lstm_backward_scratch_floats(s));
  if (k.lstm_backward(s, args, scratch)) {  // the weight gradients of every step at the end
    gates[std::size_t(s.n) * 4 * s.hidden] = kGatesReady;
    tape.defer(lstm_weight_gradients, &l);
  }
}

// All steps of one cell at once: dW += dG^T [X | H] over the stacked rows of every step.
void lstm_weight_gradients(Tape& tape, const void* key) {
  const auto& l = *static_cast<const LstmCell*>(key);
  const std::size_t G = 4 * std::size_t(l.hidden);
  int rows = 0;
  auto ready = [&](const TapeNode& node) {
    if (node.backward != lstm_backward || node.op != key) {
      return 0;
    }
    const int n = static_cast<int>(tape.shape(Var{node.in[0]})[0]);
    return static_cast<const float*>(node.saved)[std::size_t(n) * G] == kGatesReady ? n : 0;
  };
  for (const TapeNode& node : tape.nodes()) {
    rows += ready(node);
  }
  if (rows == 0) {
    return;
  }
  const ops::LstmShape s{rows, l.in, l.hidden};
  float* dg = tape.temp(std::size_t(rows) * G);
  float* xs = tape.temp(std::size_t(rows) * l.in);
  float* hs = tape.temp(std::size_t(rows) * l.hidden);
  float* scratch = tape.temp(ops::lstm_backward_weights_scratch_floats(s));
  std::size_t r = 0;
  for (const TapeNode& node : tape.nodes()) {
    const std::size_t n = static_cast<std::size_t>(ready(node));
    if (n == 0) {
      continue;
    }
    std::memcpy(dg + r * G, node.saved, n * G * sizeof(float));
    std::memcpy(xs + r * l.in, tape.data(Var{node.in[0]}), n * l.in * sizeof(float));
    std::memcpy(hs + r * l.hidden, tape.data(Var{node.in[1]}), n * l.hidden * sizeof(float));
    r += n;
  }
  // A weight gradient left zero by zero_grad() is stored, not added to.
  bool store_ih = false, store_hh = false;
  float* dw_ih = l.w_ih.grad_for_overwrite(&store_ih);
  float* dw_hh = l.w_hh.grad_for_overwrite(&store_hh);
  tape.kernels().lstm_backward_weights(s, dg, xs, hs, dw_ih, dw_hh, l.b_ih.grad().data(),
                                       l.b_hh.grad().data(), scratch, store_ih, store_hh);
}
}  // namespace

// ---- ReLU ------------------------------------------------------------------------------------
Var relu(Tape& tape, Var x) {
  const Var y = tape.make(tape.shape(x), any_requires_grad(tape, {x}));
  const std::size_t n = static_cast<std::size_t>(tape.shape(x).numel());
  tape.kernels().relu_forward(tape.data(x), tape.mutable_data(y), n);
  TapeNode node;
  node.backward = relu_backward_node;
  node.in[0] = x.id;
  node.out[0] = y.id;
  if (tape.requires_grad(y)) {
    tape.record(node);
  }
  return y;
}

namespace {
void relu_backward_node(Tape& tape, const TapeNode& node) {
  const Var x{node.in[0]}, y{node.out[0]};
  if (!needs_grad(tape, x)) {
    return;
  }
  const std::size_t n = static_cast<std::size_t>(tape.shape(y).numel());
  tape.kernels().relu_backward(tape.data(y), tape.grad_or_null(y), tape.grad(x), n);
}
}  // namespace

// ---- max-pool --------------------------------------------------------------------------------
Var maxpool(Tape& tape, Var x, int k) {
  tape.begin_op();
  const Shape& s = tape.shape(x);
  expect(s.rank == 4, [&] { return "maxpool: expected NCHW input, got " + s.to_string(); });
  const ops::MaxPoolShape ps{static_cast<int>(s[0] * s[1]), static_cast<int>(s[2]),
                             static_cast<int>(s[3]), k};
  expect(k >= 1 && k <= 16 && k <= ps.h && k <= ps.w,
         [&] { return "maxpool: window " + std::to_string(k) + " does not fit " + s.to_string(); });
  const bool grad = any_requires_grad(tape, {x});
  const Var y = tape.make(Shape::nchw(s[0], s[1], ps.out_h(), ps.out_w()), grad);
  const std::size_t n = static_cast<std::size_t>(tape.shape(y).numel());
  std::uint8_t* argmax = tape.saved_as<std::uint8_t>(n);
  tape.kernels().maxpool_forward(ps, tape.data(x), tape.mutable_data(y), argmax);
  TapeNode node;
  node.backward = maxpool_backward_node;
  node.in[0] = x.id;
  node.out[0] = y.id;
  node.saved = argmax;
  node.iarg = k;
  if (tape.requires_grad(y)) {
    tape.record(node);
  }
  return y;
}

namespace {
void maxpool_backward_node(Tape& tape, const TapeNode& node) {
  const Var x{node.in[0]}, y{node.out[0]};
  if (!needs_grad(tape, x)) {
    return;
  }
  const Shape& s = tape.shape(x);
  const ops::MaxPoolShape ps{static_cast<int>(s[0] * s[1]), static_cast<int>(s[2]),
                             static_cast<int>(s[3]), node.iarg};
  tape.kernels().maxpool_backward(ps, tape.grad_or_null(y),
                                  static_cast<const std::uint8_t*>(node.saved), tape.grad(x));
}
}  // namespace

// ---- concat ----------------------------------------------------------------------------------
Var concat(Tape& tape, Var a, Var b) {
  const Shape& sa = tape.shape(a);
  const Shape& sb = tape.shape(b);
  expect(sa[0] == sb[0], [&] {
    return "concat: batch sizes differ: " + sa.to_string() + " and " + sb.to_string();
  });
  const std::size_t rows = static_cast<std::size_t>(sa[0]);
  const std::size_t na = static_cast<std::size_t>(sa.numel()) / rows;
  const std::size_t nb = static_cast<std::size_t>(sb.numel()) / rows;
  const Var y = tape.make(Shape::nc(sa[0], static_cast<std::int64_t>(na + nb)),
                          any_requires_grad(tape, {a, b}));
  tape.kernels().concat_forward(tape.data(a), na, tape.data(b), nb, tape.mutable_data(y), rows);
  TapeNode node;
  node.backward = concat_backward_node;
  node.in[0] = a.id;
  node.in[1] = b.id;
  node.out[0] = y.id;
  if (tape.requires_grad(y)) {
    tape.record(node);
  }
  return y;
}

namespace {
void concat_backward_node(Tape& tape, const TapeNode& node) {
  const Var a{node.in[0]}, b{node.in[1]}, y{node.out[0]};
  const std::size_t rows = static_cast<std::size_t>(tape.shape(a)[0]);
  const std::size_t na = static_cast<std::size_t>(tape.shape(a).numel()) / rows;
  const std::size_t nb = static_cast<std::size_t>(tape.shape(b).numel()) / rows;
  tape.kernels().concat_backward(tape.grad_or_null(y), na, nb, grad_if(tape, a), grad_if(tape, b),
                                 rows);
}
}  // namespace

// ---- stack rows ------------------------------------------------------------------------------
Var stack_rows(Tape& tape, const std::vector<Var>& parts) {
  expect(!parts.empty(), [] { return std::string("stack_rows: no parts"); });
  const Shape& s0 = tape.shape(parts[0]);
  const std::int64_t f = s0.numel() / s0[0];
  std::int64_t rows = 0;
  bool grad = false;
  for (Var p : parts) {
    const Shape& s = tape.shape(p);
    expect(s.numel() == s[0] * f, [&] {
      return "stack_rows: parts of " + std::to_string(f) + " features per row, got " +
             s.to_string();
    });
    rows += s[0];
    grad = grad || tape.requires_grad(p);
  }
  const Var y = tape.make(Shape::nc(rows, f), grad);
  float* out = tape.mutable_data(y);
  for (Var p : parts) {
    const std::size_t n = static_cast<std::size_t>(tape.shape(p).numel());
    std::memcpy(out, tape.data(p), n * sizeof(float));
    out += n;
  }
  if (tape.requires_grad(y) && tape.recording()) {
    TapeNode node;
    node.backward = stack_rows_backward_node;
    node.out[0] = y.id;
    int* ids = tape.saved_as<int>(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) {
      ids[i] = parts[i].id;
    }
    node.saved = ids;
    node.iarg = static_cast<int>(parts.size());
    tape.record(node);
  }
  return y;
}

namespace {
// node.saved holds the parts' ids, node.iarg their count.
void stack_rows_backward_node(Tape& tape, const TapeNode& node) {
  const float* gy = tape.grad_or_null(Var{node.out[0]});
  const int* parts = static_cast<const int*>(node.saved);
  for (int i = 0; i < node.iarg; ++i) {
    const Var p{parts[i]};
    const std::size_t n = static_cast<std::size_t>(tape.shape(p).numel());
    if (needs_grad(tape, p)) {
      float* g = tape.grad(p);
      for (std::size_t j = 0; j < n; ++j) {
        g[j] += gy[j];
      }
    }
    gy += n;
  }
}
}  // namespace

// ---- quaternion normalization ----------------------------------------------------------------
Var quat_normalize(Tape& tape, Var q) {
  const Shape& s = tape.shape(q);
  expect(s.numel() == s[0] * 4,
         [&] { return "quat_normalize: expected [n][4], got " + s.to_string(); });
  const Var y = tape.make(s, any_requires_grad(tape, {q}));
  const std::size_t rows = static_cast<std::size_t>(s[0]);
  tape.kernels().quat_normalize_forward(tape.data(q), tape.mutable_data(y), rows);
  TapeNode node;
  node.backward = normalize_backward_node;
  node.in[0] = q.id;
  node.out[0] = y.id;
  if (tape.requires_grad(y)) {
    tape.record(node);
  }
  return y;
}

namespace {
void normalize_backward_node(Tape& tape, const TapeNode& node) {
  const Var q{node.in[0]}, y{node.out[0]};
  if (!needs_grad(tape, q)) {
    return;
  }
  const std::size_t rows = static_cast<std::size_t>(tape.shape(q)[0]);
  tape.kernels().quat_normalize_backward(tape.data(q), tape.grad_or_null(y), tape.grad(q), rows);
}
}  // namespace

}  // namespace dvs::engine::nn
