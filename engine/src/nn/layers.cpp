#include "dvs/engine/nn/layers.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "dvs/engine/ops/conv.hpp"
#include "dvs/engine/ops/elementwise.hpp"
#include "dvs/engine/ops/linear.hpp"
#include "dvs/engine/ops/pool.hpp"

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

ops::Conv3x3Shape conv_shape(const Tape& tape, Var x, const Conv3x3& layer) {
  const Shape& s = tape.shape(x);
  expect(s.rank == 4 && s[1] == layer.cin, [&] {
    return layer.weight.name + ": expected input [n][" + std::to_string(layer.cin) +
           "][h][w], got " + s.to_string();
  });
  return {static_cast<int>(s[0]), layer.cin, layer.cout, static_cast<int>(s[2]),
          static_cast<int>(s[3])};
}

// ---- conv (+ ReLU) ----
void conv_backward(Tape& tape, const TapeNode& node) {
  const auto& layer = *static_cast<const Conv3x3*>(node.op);
  const Var x{node.in[0]}, y{node.out[0]};
  const ops::Conv3x3Shape s = conv_shape(tape, x, layer);
  const float* gy = tape.grad_or_null(y);
  float* dy = tape.temp(s.out_numel());
  if (node.iarg) {  // ReLU: only positive outputs pass the gradient
    std::memset(dy, 0, s.out_numel() * sizeof(float));
    ops::relu_backward_reference(tape.data(y), gy, dy, s.out_numel());
  } else {
    std::memcpy(dy, gy, s.out_numel() * sizeof(float));
  }
  float* dx = grad_if(tape, x);
  if (tape.backend().reference) {
    ops::conv3x3_backward_reference(s, tape.data(x), layer.weight.value.data(), dy, dx,
                                    layer.weight.grad().data(), layer.bias.grad().data());
  } else {
    float* scratch = tape.temp(ops::conv3x3_backward_scratch_floats(s));
    ops::conv3x3_backward(s, tape.data(x), layer.weight.value.data(), dy, dx,
                          layer.weight.grad().data(), layer.bias.grad().data(), scratch,
                          tape.backend().level);
  }
}

// ---- fused conv + ReLU + max-pool ----
void conv_pool_backward(Tape& tape, const TapeNode& node) {
  const auto& layer = *static_cast<const Conv3x3*>(node.op);
  const Var x{node.in[0]}, y{node.out[0]};
  const ops::Conv3x3Shape s = conv_shape(tape, x, layer);
  const int k = node.iarg;
  const auto* argmax = static_cast<const std::uint8_t*>(node.saved);
  float* dx = grad_if(tape, x);  // null for the first conv: its input is the flow
  if (tape.backend().reference) {
    ops::conv3x3_relu_maxpool_backward_reference(
        s, k, tape.data(x), layer.weight.value.data(), tape.data(y), tape.grad_or_null(y), argmax,
        dx, layer.weight.grad().data(), layer.bias.grad().data());
    return;
  }
  float* scratch = tape.temp(ops::conv3x3_relu_maxpool_backward_scratch_floats(s));
  ops::conv3x3_relu_maxpool_backward(s, k, tape.data(x), layer.weight.value.data(), tape.data(y),
                                     tape.grad_or_null(y), argmax, dx, layer.weight.grad().data(),
                                     layer.bias.grad().data(), scratch, tape.backend().level);
}

// ---- linear (+ ReLU) ----
void linear_backward(Tape& tape, const TapeNode& node) {
  const auto& layer = *static_cast<const Linear*>(node.op);
  const Var x{node.in[0]}, y{node.out[0]};
  const ops::LinearShape s{static_cast<int>(tape.shape(x)[0]), layer.in, layer.out};
  const std::size_t n = std::size_t(s.n) * s.out;
  const float* gy = tape.grad_or_null(y);
  float* dy = tape.temp(n);
  if (node.iarg) {
    std::memset(dy, 0, n * sizeof(float));
    ops::relu_backward_reference(tape.data(y), gy, dy, n);
  } else {
    std::memcpy(dy, gy, n * sizeof(float));
  }
  float* dx = grad_if(tape, x);
  if (tape.backend().reference) {
    ops::linear_backward_reference(s, tape.data(x), layer.weight.value.data(), dy, dx,
                                   layer.weight.grad().data(), layer.bias.grad().data());
  } else {
    ops::linear_backward(s, tape.data(x), layer.weight.value.data(), dy, dx,
                         layer.weight.grad().data(), layer.bias.grad().data(),
                         tape.backend().level);
  }
}

// ---- LSTM cell ----
// The saved buffer: the gate activations [n][4H], then one float that the SIMD backward sets to 1
// once it has turned them into the gate gradients (kGatesReady), which the deferred weight
// gradient gathers over every step of the tape.
constexpr float kGatesReady = 1.0f;
std::size_t lstm_saved_floats(int n, int hidden) {
  return std::size_t(n) * 4 * hidden + 1;
}

void lstm_backward(Tape& tape, const TapeNode& node);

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
  ops::lstm_backward_weights(s, dg, xs, hs, dw_ih, dw_hh, l.b_ih.grad().data(),
                             l.b_hh.grad().data(), scratch, tape.backend().level, store_ih,
                             store_hh);
}

void lstm_backward(Tape& tape, const TapeNode& node) {
  const auto& layer = *static_cast<const LstmCell*>(node.op);
  const Var x{node.in[0]}, h{node.in[1]}, c{node.in[2]};
  const Var h_out{node.out[0]}, c_out{node.out[1]};
  const ops::LstmShape s{static_cast<int>(tape.shape(x)[0]), layer.in, layer.hidden};
  float* gates = static_cast<float*>(node.saved);
  float* dx = grad_if(tape, x);
  float* dh = grad_if(tape, h);
  float* dc = grad_if(tape, c);
  const float* ghy = tape.grad_or_null(h_out);
  const float* gcy = tape.grad_or_null(c_out);
  auto& l = layer;
  if (tape.backend().reference) {
    float* scratch = tape.temp(std::size_t(s.n) * 4 * s.hidden);
    ops::lstm_backward_reference(s, tape.data(x), tape.data(h), tape.data(c), l.w_ih.value.data(),
                                 l.w_hh.value.data(), gates, tape.data(c_out), ghy, gcy, dx, dh, dc,
                                 l.w_ih.grad().data(), l.w_hh.grad().data(), l.b_ih.grad().data(),
                                 l.b_hh.grad().data(), scratch);
    return;
  }
  // Gate gradients and input gradients now; the weight gradients of every step at the end.
  float* scratch = tape.temp(ops::lstm_backward_inputs_scratch_floats(s));
  ops::lstm_backward_inputs(s, l.w_ih.value.data(), l.w_hh.value.data(), &l.packed(), tape.data(c),
                            gates, tape.data(c_out), ghy, gcy, dx, dh, dc, scratch,
                            tape.backend().level);
  gates[std::size_t(s.n) * 4 * s.hidden] = kGatesReady;
  tape.defer(lstm_weight_gradients, &layer);
}

void relu_backward_node(Tape& tape, const TapeNode& node) {
  const Var x{node.in[0]}, y{node.out[0]};
  if (!needs_grad(tape, x)) {
    return;
  }
  const std::size_t n = static_cast<std::size_t>(tape.shape(y).numel());
  ops::relu_backward(tape.data(y), tape.grad_or_null(y), tape.grad(x), n, tape.backend().level);
}

void maxpool_backward_node(Tape& tape, const TapeNode& node) {
  const Var x{node.in[0]}, y{node.out[0]};
  if (!needs_grad(tape, x)) {
    return;
  }
  const Shape& s = tape.shape(x);
  const ops::MaxPoolShape ps{static_cast<int>(s[0] * s[1]), static_cast<int>(s[2]),
                             static_cast<int>(s[3]), node.iarg};
  ops::maxpool_backward(ps, tape.grad_or_null(y), static_cast<const std::uint8_t*>(node.saved),
                        tape.grad(x), tape.backend().level);
}

void concat_backward_node(Tape& tape, const TapeNode& node) {
  const Var a{node.in[0]}, b{node.in[1]}, y{node.out[0]};
  const std::size_t rows = static_cast<std::size_t>(tape.shape(a)[0]);
  const std::size_t na = static_cast<std::size_t>(tape.shape(a).numel()) / rows;
  const std::size_t nb = static_cast<std::size_t>(tape.shape(b).numel()) / rows;
  ops::concat_backward(tape.grad_or_null(y), na, nb, grad_if(tape, a), grad_if(tape, b), rows,
                       tape.backend().level);
}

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

void normalize_backward_node(Tape& tape, const TapeNode& node) {
  const Var q{node.in[0]}, y{node.out[0]};
  if (!needs_grad(tape, q)) {
    return;
  }
  const std::size_t rows = static_cast<std::size_t>(tape.shape(q)[0]);
  if (tape.backend().reference) {
    ops::quat_normalize_backward_reference(tape.data(q), tape.grad_or_null(y), tape.grad(q), rows);
  } else {
    ops::quat_normalize_backward(tape.data(q), tape.grad_or_null(y), tape.grad(q), rows,
                                 tape.backend().level);
  }
}

bool any_requires_grad(const Tape& tape, std::initializer_list<Var> vars) {
  for (Var v : vars) {
    if (tape.requires_grad(v)) {
      return true;
    }
  }
  return false;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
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

const float* Conv3x3::channels_last(const ops::Conv3x3Shape& s) const {
  if (!ops::conv3x3_prefers_channels_last(s)) {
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
  const ops::Conv3x3Shape s = conv_shape(tape, x, *this);
  const Var y = tape.make(Shape::nchw(s.n, s.cout, s.h, s.w), true);
  float* yd = tape.mutable_data(y);
  if (tape.backend().reference) {
    ops::conv3x3_forward_reference(s, tape.data(x), weight.value.data(), bias.value.data(), yd);
    if (relu) {
      ops::relu_forward_reference(yd, yd, s.out_numel());
    }
  } else {
    float* scratch = tape.temp(ops::conv3x3_scratch_floats(s));
    ops::conv3x3_forward(s, tape.data(x), weight.value.data(), bias.value.data(), yd, relu, scratch,
                         tape.backend().level, channels_last(s));
  }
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

Var Conv3x3::forward_relu_pool(Tape& tape, Var x, int k) const {
  tape.begin_op();
  const ops::Conv3x3Shape s = conv_shape(tape, x, *this);
  expect(k >= 1 && k <= 16 && k <= s.h && k <= s.w, [&] {
    return weight.name + ": pool " + std::to_string(k) + " does not fit " +
           tape.shape(x).to_string();
  });
  const ops::MaxPoolShape ps{s.n * s.cout, s.h, s.w, k};
  const Var y = tape.make(Shape::nchw(s.n, s.cout, ps.out_h(), ps.out_w()), true);
  const std::size_t pooled = static_cast<std::size_t>(tape.shape(y).numel());
  std::uint8_t* argmax = tape.recording() ? tape.saved_as<std::uint8_t>(pooled) : nullptr;
  float* yd = tape.mutable_data(y);
  if (tape.backend().reference) {
    float* conv = tape.temp(s.out_numel());
    ops::conv3x3_forward_reference(s, tape.data(x), weight.value.data(), bias.value.data(), conv);
    ops::relu_forward_reference(conv, conv, s.out_numel());
    ops::maxpool_forward_reference(ps, conv, yd, argmax);
  } else {
    float* scratch = tape.temp(ops::conv3x3_scratch_floats(s));
    ops::conv3x3_relu_maxpool_forward(s, k, tape.data(x), weight.value.data(), bias.value.data(),
                                      yd, argmax, scratch, tape.backend().level, channels_last(s));
  }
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

// ---------------------------------------------------------------------------------------------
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
  float* yd = tape.mutable_data(y);
  if (tape.backend().reference) {
    ops::linear_forward_reference(s, tape.data(x), weight.value.data(), bias.value.data(), yd);
    if (relu) {
      ops::relu_forward_reference(yd, yd, std::size_t(s.n) * out);
    }
  } else {
    ops::linear_forward(s, tape.data(x), weight.value.data(), bias.value.data(), yd, relu,
                        tape.backend().level);
  }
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

// ---------------------------------------------------------------------------------------------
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
  if (tape.backend().reference) {
    ops::lstm_forward_reference(s, tape.data(x), tape.data(state.h), tape.data(state.c),
                                w_ih.value.data(), w_hh.value.data(), b_ih.value.data(),
                                b_hh.value.data(), tape.mutable_data(out.h),
                                tape.mutable_data(out.c), gates);
  } else {
    ops::lstm_forward(s, packed(), tape.data(x), tape.data(state.h), tape.data(state.c),
                      tape.mutable_data(out.h), tape.mutable_data(out.c), gates,
                      tape.backend().level);
  }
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

// ---------------------------------------------------------------------------------------------
Var relu(Tape& tape, Var x) {
  const Var y = tape.make(tape.shape(x), any_requires_grad(tape, {x}));
  const std::size_t n = static_cast<std::size_t>(tape.shape(x).numel());
  if (tape.backend().reference) {
    ops::relu_forward_reference(tape.data(x), tape.mutable_data(y), n);
  } else {
    ops::relu_forward(tape.data(x), tape.mutable_data(y), n, tape.backend().level);
  }
  TapeNode node;
  node.backward = relu_backward_node;
  node.in[0] = x.id;
  node.out[0] = y.id;
  if (tape.requires_grad(y)) {
    tape.record(node);
  }
  return y;
}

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
  if (tape.backend().reference) {
    ops::maxpool_forward_reference(ps, tape.data(x), tape.mutable_data(y), argmax);
  } else {
    ops::maxpool_forward(ps, tape.data(x), tape.mutable_data(y), argmax, tape.backend().level);
  }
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
  if (tape.backend().reference) {
    ops::concat_forward_reference(tape.data(a), na, tape.data(b), nb, tape.mutable_data(y), rows);
  } else {
    ops::concat_forward(tape.data(a), na, tape.data(b), nb, tape.mutable_data(y), rows,
                        tape.backend().level);
  }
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

Var quat_normalize(Tape& tape, Var q) {
  const Shape& s = tape.shape(q);
  expect(s.numel() == s[0] * 4,
         [&] { return "quat_normalize: expected [n][4], got " + s.to_string(); });
  const Var y = tape.make(s, any_requires_grad(tape, {q}));
  const std::size_t rows = static_cast<std::size_t>(s[0]);
  if (tape.backend().reference) {
    ops::quat_normalize_forward_reference(tape.data(q), tape.mutable_data(y), rows);
  } else {
    ops::quat_normalize_forward(tape.data(q), tape.mutable_data(y), rows, tape.backend().level);
  }
  TapeNode node;
  node.backward = normalize_backward_node;
  node.in[0] = q.id;
  node.out[0] = y.id;
  if (tape.requires_grad(y)) {
    tape.record(node);
  }
  return y;
}

}  // namespace dvs::engine::nn
