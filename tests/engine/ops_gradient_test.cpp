// Finite-difference checks of every op's backward (reference implementations, plus the optimized
// max-pool and quaternion backward at every level; the rest are held to these by ops_kernel_test).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "dvs/engine/ops/conv.hpp"
#include "dvs/engine/ops/elementwise.hpp"
#include "dvs/engine/ops/linear.hpp"
#include "dvs/engine/ops/lstm.hpp"
#include "dvs/engine/ops/pool.hpp"
#include "grad_check.hpp"
#include "test_util.hpp"

namespace dvs::engine::ops {
namespace {

using testing::expect_gradient_scaled;
using testing::TestRng;
using testing::weighted_sum;

TEST(OpGradient, Conv3x3) {
  TestRng rng(11);
  const Conv3x3Shape s{2, 3, 4, 5, 6};
  auto x = rng.vec(s.in_numel());
  auto w = rng.vec(s.weight_numel());
  auto b = rng.vec(s.cout);
  const auto r = rng.vec(s.out_numel());
  std::vector<float> y(s.out_numel());
  auto loss = [&] {
    conv3x3_forward_reference(s, x.data(), w.data(), b.data(), y.data());
    return weighted_sum(y, r);
  };
  std::vector<float> dx(x.size()), dw(w.size()), db(b.size());
  conv3x3_backward_reference(s, x.data(), w.data(), r.data(), dx.data(), dw.data(), db.data());
  expect_gradient_scaled("conv dx", x.data(), x.size(), dx, loss, 1e-2f, 2e-3);
  expect_gradient_scaled("conv dw", w.data(), w.size(), dw, loss, 1e-2f, 2e-3);
  expect_gradient_scaled("conv db", b.data(), b.size(), db, loss, 1e-2f, 2e-3);
}

TEST(OpGradient, MaxPoolRoutesToArgmax) {
  TestRng rng(12);
  const MaxPoolShape s{2, 9, 10, 4};  // floor mode: the last row and columns get no gradient
  // Distinct values at least 0.01 apart so a 1e-3 step never changes a window's winner.
  std::vector<float> x(std::size_t(s.planes) * s.h * s.w);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = 0.01f * static_cast<float>((i * 37) % x.size());
  }
  const std::size_t n = std::size_t(s.planes) * s.out_h() * s.out_w();
  const auto r = rng.vec(n);
  std::vector<float> y(n);
  std::vector<std::uint8_t> arg(n);
  auto loss = [&] {
    maxpool_forward_reference(s, x.data(), y.data(), arg.data());
    return weighted_sum(y, r);
  };
  loss();
  std::vector<float> dx(x.size());
  maxpool_backward_reference(s, r.data(), arg.data(), dx.data());
  expect_gradient_scaled("maxpool dx", x.data(), x.size(), dx, loss, 1e-3f, 1e-3);
  // The optimized backward, at every level, against the same finite differences.
  for (simd::Level level : testing::runnable_levels()) {
    std::vector<float> dxl(x.size());
    maxpool_backward(s, r.data(), arg.data(), dxl.data(), level);
    expect_gradient_scaled("maxpool dx " + std::string(simd::level_name(level)), x.data(), x.size(),
                           dxl, loss, 1e-3f, 1e-3);
  }
}

TEST(OpGradient, FusedConvReluPoolBackwardThroughUnfusedPieces) {
  // conv -> ReLU -> pool, the combination the fused forward replaces.
  TestRng rng(13);
  const Conv3x3Shape s{1, 2, 3, 8, 8};
  const int k = 4;
  auto w = rng.vec(s.weight_numel());
  const auto x = rng.vec(s.in_numel());
  const auto b = rng.vec(s.cout);
  const MaxPoolShape ps{s.n * s.cout, s.h, s.w, k};
  const std::size_t n = std::size_t(ps.planes) * ps.out_h() * ps.out_w();
  const auto r = rng.vec(n);
  std::vector<float> conv(s.out_numel()), y(n);
  std::vector<std::uint8_t> arg(n);
  auto loss = [&] {
    conv3x3_forward_reference(s, x.data(), w.data(), b.data(), conv.data());
    relu_forward_reference(conv.data(), conv.data(), conv.size());
    maxpool_forward_reference(ps, conv.data(), y.data(), arg.data());
    return weighted_sum(y, r);
  };
  loss();
  std::vector<float> dconv(conv.size()), dmask(conv.size()), dw(w.size());
  maxpool_backward_reference(ps, r.data(), arg.data(), dconv.data());
  relu_backward_reference(conv.data(), dconv.data(), dmask.data(), conv.size());
  conv3x3_backward_reference(s, x.data(), w.data(), dmask.data(), nullptr, dw.data(), nullptr);
  expect_gradient_scaled("conv-relu-pool dw", w.data(), w.size(), dw, loss, 1e-3f, 5e-3);
}

TEST(OpGradient, Relu) {
  TestRng rng(14);
  std::vector<float> x = rng.vec(50);
  for (auto& v : x) {
    v += v > 0 ? 0.1f : -0.1f;  // away from the kink
  }
  const auto r = rng.vec(50);
  std::vector<float> y(50);
  auto loss = [&] {
    relu_forward_reference(x.data(), y.data(), y.size());
    return weighted_sum(y, r);
  };
  loss();
  std::vector<float> dx(50);
  relu_backward_reference(y.data(), r.data(), dx.data(), 50);
  expect_gradient_scaled("relu dx", x.data(), x.size(), dx, loss, 1e-3f, 1e-3);
}

TEST(OpGradient, Linear) {
  TestRng rng(15);
  const LinearShape s{3, 7, 5};
  auto x = rng.vec(std::size_t(s.n) * s.in);
  auto w = rng.vec(std::size_t(s.out) * s.in);
  auto b = rng.vec(s.out);
  const auto r = rng.vec(std::size_t(s.n) * s.out);
  std::vector<float> y(r.size());
  auto loss = [&] {
    linear_forward_reference(s, x.data(), w.data(), b.data(), y.data());
    return weighted_sum(y, r);
  };
  std::vector<float> dx(x.size()), dw(w.size()), db(b.size());
  linear_backward_reference(s, x.data(), w.data(), r.data(), dx.data(), dw.data(), db.data());
  expect_gradient_scaled("linear dx", x.data(), x.size(), dx, loss, 1e-2f, 1e-3);
  expect_gradient_scaled("linear dw", w.data(), w.size(), dw, loss, 1e-2f, 1e-3);
  expect_gradient_scaled("linear db", b.data(), b.size(), db, loss, 1e-2f, 1e-3);
}

TEST(OpGradient, Concat) {
  TestRng rng(16);
  auto a = rng.vec(2 * 3);
  auto b = rng.vec(2 * 5);
  const auto r = rng.vec(2 * 8);
  std::vector<float> y(16);
  auto loss = [&] {
    concat_forward_reference(a.data(), 3, b.data(), 5, y.data(), 2);
    return weighted_sum(y, r);
  };
  std::vector<float> da(a.size()), db(b.size());
  concat_backward_reference(r.data(), 3, 5, da.data(), db.data(), 2);
  expect_gradient_scaled("concat da", a.data(), a.size(), da, loss, 1e-2f, 1e-4);
  expect_gradient_scaled("concat db", b.data(), b.size(), db, loss, 1e-2f, 1e-4);
}

TEST(OpGradient, QuaternionNormalize) {
  TestRng rng(17);
  std::vector<float> q = rng.vec(3 * 4);
  q[8] = q[9] = q[10] = q[11] = 0.0f;  // third row below the threshold: identity
  q[9] = 1e-7f;
  const auto r = rng.vec(12);
  std::vector<float> y(12);
  auto loss = [&] {
    quat_normalize_forward_reference(q.data(), y.data(), 3);
    return weighted_sum(y, r);
  };
  std::vector<float> dq(12);
  quat_normalize_backward_reference(q.data(), r.data(), dq.data(), 3);
  // Rows 0 and 1 by finite differences; row 2 is the identity by definition.
  std::vector<float> first(dq.begin(), dq.begin() + 8);
  expect_gradient_scaled("normalize dq", q.data(), 8, first, loss, 1e-3f, 2e-3);
  for (int i = 8; i < 12; ++i) {
    EXPECT_EQ(dq[i], r[i]);
  }
  // The optimized backward, at every level, against the same finite differences.
  for (simd::Level level : testing::runnable_levels()) {
    std::vector<float> dql(12);
    quat_normalize_backward(q.data(), r.data(), dql.data(), 3, level);
    std::vector<float> head(dql.begin(), dql.begin() + 8);
    expect_gradient_scaled("normalize dq " + std::string(simd::level_name(level)), q.data(), 8,
                           head, loss, 1e-3f, 2e-3);
    for (int i = 8; i < 12; ++i) {
      EXPECT_EQ(dql[i], r[i]);
    }
  }
}

TEST(OpGradient, LstmCell) {
  TestRng rng(18);
  const LstmShape s{2, 5, 3};
  const std::size_t H = 3;
  auto x = rng.vec(s.n * s.in);
  auto h = rng.vec(s.n * H);
  auto c = rng.vec(s.n * H);
  auto wi = rng.vec(4 * H * s.in);
  auto wh = rng.vec(4 * H * H);
  auto bi = rng.vec(4 * H);
  auto bh = rng.vec(4 * H);
  const auto rh = rng.vec(s.n * H);
  const auto rc = rng.vec(s.n * H);
  std::vector<float> ho(s.n * H), co(s.n * H), gates(s.n * 4 * H);
  auto loss = [&] {
    lstm_forward_reference(s, x.data(), h.data(), c.data(), wi.data(), wh.data(), bi.data(),
                           bh.data(), ho.data(), co.data(), gates.data());
    return weighted_sum(ho, rh) + weighted_sum(co, rc);
  };
  loss();
  std::vector<float> dx(x.size()), dh(h.size()), dc(c.size()), dwi(wi.size()), dwh(wh.size()),
      dbi(bi.size()), dbh(bh.size()), scratch(s.n * 4 * H);
  lstm_backward_reference(s, x.data(), h.data(), c.data(), wi.data(), wh.data(), gates.data(),
                          co.data(), rh.data(), rc.data(), dx.data(), dh.data(), dc.data(),
                          dwi.data(), dwh.data(), dbi.data(), dbh.data(), scratch.data());
  expect_gradient_scaled("lstm dx", x.data(), x.size(), dx, loss, 1e-3f, 2e-3);
  expect_gradient_scaled("lstm dh", h.data(), h.size(), dh, loss, 1e-3f, 2e-3);
  expect_gradient_scaled("lstm dc", c.data(), c.size(), dc, loss, 1e-3f, 2e-3);
  expect_gradient_scaled("lstm dw_ih", wi.data(), wi.size(), dwi, loss, 1e-3f, 2e-3);
  expect_gradient_scaled("lstm dw_hh", wh.data(), wh.size(), dwh, loss, 1e-3f, 2e-3);
  expect_gradient_scaled("lstm db_ih", bi.data(), bi.size(), dbi, loss, 1e-3f, 2e-3);
  expect_gradient_scaled("lstm db_hh", bh.data(), bh.size(), dbh, loss, 1e-3f, 2e-3);
  // The optimized backward (gate gradients in registers + blocked products) against the same
  // finite differences, every output, at every level, and against the reference within the
  // rounding of its sums (4H terms for dx and dh, n for the parameters).
  loss();
  std::vector<float> scratch_simd(lstm_backward_scratch_floats(s));
  for (simd::Level level : testing::runnable_levels()) {
    const std::string at(simd::level_name(level));
    std::vector<float> ex(x.size()), eh(h.size()), ec(c.size()), ewi(wi.size()), ewh(wh.size()),
        ebi(bi.size()), ebh(bh.size());
    lstm_backward(s, x.data(), h.data(), c.data(), wi.data(), wh.data(), gates.data(), co.data(),
                  rh.data(), rc.data(), ex.data(), eh.data(), ec.data(), ewi.data(), ewh.data(),
                  ebi.data(), ebh.data(), scratch_simd.data(), level);
    const double bx = testing::accumulation_bound(4.0 * H + 1, 4.0 * H + 1.0) + 1e-5;
    const double bp = testing::accumulation_bound(s.n + 1.0, s.n + 1.0) + 1e-5;
    struct Out {
      const char* name;
      const std::vector<float>& got;
      const std::vector<float>& ref;
      double tol;
    };
    for (const Out& o : {Out{"dx", ex, dx, bx}, Out{"dh", eh, dh, bx}, Out{"dc", ec, dc, 1e-5},
                         Out{"dw_ih", ewi, dwi, bp}, Out{"dw_hh", ewh, dwh, bp},
                         Out{"db_ih", ebi, dbi, bp}, Out{"db_hh", ebh, dbh, bp}}) {
      for (std::size_t i = 0; i < o.ref.size(); ++i) {
        ASSERT_NEAR(o.got[i], o.ref[i], o.tol) << at << " " << o.name << " " << i;
      }
    }
    testing::expect_gradient_scaled(at + " lstm dx", x.data(), x.size(), ex, loss, 1e-2f, 1e-3);
    testing::expect_gradient_scaled(at + " lstm dh", h.data(), h.size(), eh, loss, 1e-2f, 1e-3);
    testing::expect_gradient_scaled(at + " lstm dc", c.data(), c.size(), ec, loss, 1e-2f, 1e-3);
    testing::expect_gradient_scaled(at + " lstm dw_hh", wh.data(), wh.size(), ewh, loss, 1e-2f,
                                    1e-3);
    testing::expect_gradient_scaled(at + " lstm db_hh", bh.data(), bh.size(), ebh, loss, 1e-2f,
                                    1e-3);
  }
}

}  // namespace
}  // namespace dvs::engine::ops
