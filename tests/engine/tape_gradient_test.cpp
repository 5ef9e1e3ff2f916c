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
  conv.weight.zero_grad();
  conv.bias.zero_grad();
  tape.backward();
  std::vector<float> dx;
  if (k.input_grad) {
    dx.assign(tape.grad_or_null(in), tape.grad_or_null(in) + x.size());
  }
  const std::vector<float> dw(conv.weight.grad().data(),
                              conv.weight.grad().data() + conv.weight.grad().numel());
  const std::vector<float> db(conv.bias.grad().data(),
                              conv.bias.grad().data() + conv.bias.grad().numel());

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

// Tape::rows (a view whose gradient is part of its root's) and stack_rows, as the batched
// encoder uses them: a row used twice accumulates, an unused row gets nothing, and a view of a
// reshaped value lands in the right place of the root's gradient.
TEST(TapeGradient, RowViewsAndStackRowsMatchFiniteDifferences) {
  TestRng rng(8);
  std::vector<float> a = rng.vec(4 * 3), b = rng.vec(2 * 6);
  const std::vector<float> r = rng.vec(6 * 3);
  auto build = [&](Tape& tape, Var* va, Var* vb) {
    *va = tape.make(Shape::nc(4, 3), true);
    *vb = tape.make(Shape::nc(2, 6), true);
    std::memcpy(tape.mutable_data(*va), a.data(), a.size() * sizeof(float));
    std::memcpy(tape.mutable_data(*vb), b.data(), b.size() * sizeof(float));
    const Var b_rows = tape.reshape(*vb, Shape::nc(4, 3));  // b's second row is rows 2..3
    return stack_rows(tape, {tape.rows(*va, 2, 2), tape.rows(*va, 0, 1), tape.rows(b_rows, 3, 1),
                             tape.rows(*va, 3, 1), tape.rows(b_rows, 0, 1)});
  };
  auto loss_of = [&](Tape& tape, Var y) {
    EXPECT_EQ(tape.shape(y).to_string(), Shape::nc(6, 3).to_string());
    double s = 0.0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      s += double(tape.data(y)[i]) * r[i];
    }
    return s;
  };
  Tape tape;
  Var va, vb;
  const Var y = build(tape, &va, &vb);
  std::memcpy(tape.grad(y), r.data(), r.size() * sizeof(float));
  tape.backward();
  const std::vector<float> da(tape.grad_or_null(va), tape.grad_or_null(va) + a.size());
  const std::vector<float> db(tape.grad_or_null(vb), tape.grad_or_null(vb) + b.size());
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(da[3 + j], 0.0f) << "row 1 of a is not used";
    EXPECT_EQ(da[9 + j], r[3 + j] + r[12 + j]) << "row 3 of a is used twice";
    EXPECT_EQ(db[9 + j], r[9 + j]) << "b's last three floats are stacked fourth";
    EXPECT_EQ(db[j], r[15 + j]) << "b's first three floats are stacked last";
  }
  auto loss = [&] {
    Tape probe;
    Var pa, pb;
    return loss_of(probe, build(probe, &pa, &pb));
  };
  expect_gradient_scaled("da", a.data(), a.size(), da, loss, 1e-2f, 1e-4);
  expect_gradient_scaled("db", b.data(), b.size(), db, loss, 1e-2f, 1e-4);

  Tape bad;
  const Var v = bad.make(Shape::nc(2, 3), true);
  EXPECT_THROW(bad.rows(v, 1, 2), std::invalid_argument);
  EXPECT_THROW(bad.rows(v, -1, 1), std::invalid_argument);
  EXPECT_THROW(stack_rows(bad, {v, bad.make(Shape::nc(1, 4), true)}), std::invalid_argument);
  EXPECT_THROW(stack_rows(bad, {}), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::engine::nn
