// The layers' tape nodes as training runs them (a recording tape, the input requiring grad or
// not, the optimized kernels at every level and the reference backend), against central finite
// differences of the same layer's inference forward. Every gradient tensor is judged on its own
// scale (expect_gradient_scaled), so a zero or sign-flipped dx, dweight or dbias fails.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "dvs/engine/autodiff/tape.hpp"
#include "dvs/engine/nn/layers.hpp"
#include "grad_check.hpp"
#include "test_util.hpp"

namespace dvs::engine::nn {
namespace {

using testing::expect_gradient_scaled;
using testing::TestRng;

std::vector<Backend> backends() {
  std::vector<Backend> out{Backend{simd::best_level(), true}};
  for (simd::Level l : testing::runnable_levels()) {
    out.push_back(Backend{l, false});
  }
  return out;
}

std::string backend_name(const Backend& b) {
  return b.reference ? "reference" : std::string(simd::level_name(b.level));
}

struct ConvCase {
  int n, cin, cout, h, w, pool;  // pool 0: conv + ReLU; else fused conv + ReLU + pool
  bool input_grad;               // false: the input is a constant (the first conv)
};

// loss = sum r * layer(x), with r fixed; the forward under test is the recorded one.
void check_conv_node(const ConvCase& k, const Backend& backend) {
  SCOPED_TRACE(backend_name(backend) + " n=" + std::to_string(k.n) +
               " cin=" + std::to_string(k.cin) + " cout=" + std::to_string(k.cout) + " " +
               std::to_string(k.h) + "x" + std::to_string(k.w) + " pool=" + std::to_string(k.pool));
  Conv3x3 conv("conv", k.cin, k.cout);
  Rng init(3);
  conv.init(init);
  TestRng rng(21);
  for (std::int64_t i = 0; i < conv.bias.value.numel(); ++i) {
    conv.bias.value[i] = rng.uniform(-0.3f, 0.3f);  // some outputs below zero, most above
  }
  ++conv.bias.version;
  std::vector<float> x = rng.vec(std::size_t(k.n) * k.cin * k.h * k.w);
  const Shape xs = Shape::nchw(k.n, k.cin, k.h, k.w);
  auto forward = [&](Tape& tape, Var in) {
    return k.pool > 0 ? conv.forward_relu_pool(tape, in, k.pool) : conv.forward(tape, in, true);
  };
  Tape tape(true, backend);
  Var in;
  if (k.input_grad) {
    in = tape.make(xs, true);
    std::memcpy(tape.mutable_data(in), x.data(), x.size() * sizeof(float));
  } else {
    in = tape.constant(x.data(), xs);
  }
  const Var y = forward(tape, in);
  const std::size_t ny = static_cast<std::size_t>(tape.shape(y).numel());
  const std::vector<float> r = rng.vec(ny);
  std::memcpy(tape.grad(y), r.data(), ny * sizeof(float));
  conv.weight.grad.fill(0.0f);
  conv.bias.grad.fill(0.0f);
  tape.backward();
  std::vector<float> dx;
  if (k.input_grad) {
    dx.assign(tape.grad_or_null(in), tape.grad_or_null(in) + x.size());
  }
  const std::vector<float> dw(conv.weight.grad.data(),
                              conv.weight.grad.data() + conv.weight.grad.numel());
  const std::vector<float> db(conv.bias.grad.data(),
                              conv.bias.grad.data() + conv.bias.grad.numel());

  Tape probe(false, backend);
  auto loss = [&] {
    ++conv.weight.version;  // the channels-last packing follows each perturbation
    ++conv.bias.version;
    probe.clear();
    const Var out = forward(probe, probe.constant(x.data(), xs));
    const float* v = probe.data(out);
    double s = 0.0;
    for (std::size_t i = 0; i < ny; ++i) {
      s += double(v[i]) * r[i];
    }
    return s;
  };
  // float forward passes: eps 1e-2 keeps the rounding noise of the loss near 1e-5 of the
  // gradient scale; the kinks (ReLU, window winners) are crossed at a few indices at most.
  const double tol = 5e-3;
  if (k.input_grad) {
    expect_gradient_scaled("dx", x.data(), x.size(), dx, loss, 1e-3f, tol);
  } else {
    EXPECT_EQ(tape.grad_or_null(in), nullptr) << "a constant input received a gradient";
  }
  expect_gradient_scaled("dweight", conv.weight.value.data(), dw.size(), dw, loss, 1e-3f, tol);
  expect_gradient_scaled("dbias", conv.bias.value.data(), db.size(), db, loss, 1e-3f, tol);
}

TEST(TapeGradient, ConvReluNodeMatchesFiniteDifferences) {
  const std::vector<ConvCase> cases = {
      {2, 3, 4, 5, 6, 0, true}, {1, 4, 5, 9, 17, 0, true},  {1, 6, 9, 1, 1, 0, true},
      {1, 5, 7, 4, 7, 0, true}, {1, 2, 3, 6, 33, 0, false},
  };
  for (const Backend& b : backends()) {
    for (const ConvCase& k : cases) {
      check_conv_node(k, b);
    }
  }
}

TEST(TapeGradient, FusedConvReluPoolNodeMatchesFiniteDifferences) {
  const std::vector<ConvCase> cases = {
      {2, 3, 4, 8, 8, 4, true},    {1, 4, 8, 9, 17, 4, false}, {1, 2, 3, 7, 33, 2, true},
      {1, 5, 6, 12, 20, 3, true},  {1, 7, 9, 4, 7, 4, true},   {2, 3, 5, 9, 10, 2, true},
      {1, 4, 8, 17, 40, 4, false},
  };
  for (const Backend& b : backends()) {
    for (const ConvCase& k : cases) {
      check_conv_node(k, b);
    }
  }
}

}  // namespace
}  // namespace dvs::engine::nn
