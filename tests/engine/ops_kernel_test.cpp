// Every optimized kernel against its plain reference, at every SIMD level this CPU runs, over
// shapes that hit every lane remainder, narrow images and odd channel counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "dvs/engine/ops/conv.hpp"
#include "dvs/engine/ops/elementwise.hpp"
#include "dvs/engine/ops/gemm.hpp"
#include "dvs/engine/ops/linear.hpp"
#include "dvs/engine/ops/lstm.hpp"
#include "dvs/engine/ops/pool.hpp"
#include "dvs/engine/tensor.hpp"
#include "test_util.hpp"

namespace dvs::engine::ops {
namespace {

using testing::accumulation_bound;
using testing::runnable_levels;
using testing::TestRng;

std::vector<Conv3x3Shape> conv_shapes() {
  std::vector<Conv3x3Shape> s = {
      {1, 1, 1, 1, 1},  {1, 3, 5, 4, 7},   {2, 4, 8, 9, 17},  {1, 5, 3, 6, 33},
      {1, 2, 9, 5, 16}, {1, 8, 16, 8, 15}, {2, 3, 13, 7, 49}, {1, 16, 12, 4, 31},
      {2, 5, 35, 3, 1}, {1, 6, 64, 1, 1},  {1, 9, 31, 2, 13},
  };
  if (!testing::light_mode()) {
    s.push_back({1, 4, 8, 24, 130});
    s.push_back({1, 32, 64, 4, 7});
    s.push_back({1, 64, 128, 1, 1});
  }
  return s;
}

// |w| * |x| summed over a 3x3 window of every input channel bounds each output's error.
double conv_abs_bound(const Conv3x3Shape& s) {
  return accumulation_bound(9.0 * s.cin + 1, 9.0 * s.cin + 1.0);
}

TEST(ConvKernel, ForwardMatchesReferenceAtEveryLevel) {
  TestRng rng(1);
  for (const Conv3x3Shape& s : conv_shapes()) {
    const auto x = rng.vec(s.in_numel());
    const auto w = rng.vec(s.weight_numel());
    const auto b = rng.vec(s.cout);
    std::vector<float> ref(s.out_numel());
    conv3x3_forward_reference(s, x.data(), w.data(), b.data(), ref.data());
    for (simd::Level level : runnable_levels()) {
      for (bool relu : {false, true}) {
        std::vector<float> y(s.out_numel(), -7.0f);
        std::vector<float> scratch(conv3x3_scratch_floats(s) + 16);
        conv3x3_forward(s, x.data(), w.data(), b.data(), y.data(), relu, scratch.data(), level);
        for (std::size_t i = 0; i < y.size(); ++i) {
          const float expect = relu ? std::max(ref[i], 0.0f) : ref[i];
          ASSERT_NEAR(y[i], expect, conv_abs_bound(s))
              << simd::level_name(level) << " cin=" << s.cin << " cout=" << s.cout << " h=" << s.h
              << " w=" << s.w << " i=" << i;
        }
      }
    }
  }
}

// conv3x3 + ReLU + k x k max-pool by the plain references: what the fused kernel must give.
struct ReluPoolReference {
  std::vector<float> conv;  // after ReLU
  MaxPoolShape ps;
  std::size_t pooled = 0;
  std::vector<float> y;
  std::vector<std::uint8_t> arg;
};

ReluPoolReference relu_pool_reference(const Conv3x3Shape& s, int k, const std::vector<float>& x,
                                      const std::vector<float>& w, const std::vector<float>& b) {
  ReluPoolReference r;
  r.conv.resize(s.out_numel());
  conv3x3_forward_reference(s, x.data(), w.data(), b.data(), r.conv.data());
  relu_forward_reference(r.conv.data(), r.conv.data(), r.conv.size());
  r.ps = {s.n * s.cout, s.h, s.w, k};
  r.pooled = std::size_t(r.ps.planes) * r.ps.out_h() * r.ps.out_w();
  r.y.resize(r.pooled);
  r.arg.resize(r.pooled);
  maxpool_forward_reference(r.ps, r.conv.data(), r.y.data(), r.arg.data());
  return r;
}

TEST(ConvKernel, FusedReluMaxPoolMatchesUnfusedReference) {
  TestRng rng(2);
  std::vector<std::pair<Conv3x3Shape, int>> cases = {
      {{1, 3, 5, 8, 8}, 4},   {{2, 4, 8, 9, 17}, 4},  {{1, 2, 3, 7, 33}, 2},
      {{1, 5, 9, 12, 20}, 3}, {{1, 1, 1, 4, 4}, 4},   {{1, 8, 16, 16, 30}, 4},
      {{2, 7, 33, 4, 7}, 4},  {{1, 3, 40, 9, 11}, 2}, {{1, 32, 64, 4, 7}, 4},
      {{1, 4, 8, 9, 70}, 4},  // 17 windows a row: one group of 16 (AVX-512, k = 4) and a tail
  };
  // Two bands of padded rows, and strips away from both edges that read the image itself.
  cases.push_back({{1, 4, 8, 60, 200}, 4});
  if (!testing::light_mode()) {
    cases.push_back({{1, 4, 8, 27, 48}, 4});
  }
  for (const auto& [s, k] : cases) {
    const auto x = rng.vec(s.in_numel());
    const auto w = rng.vec(s.weight_numel());
    const auto b = rng.vec(s.cout, -0.2f, 0.2f);
    const ReluPoolReference r = relu_pool_reference(s, k, x, w, b);
    const auto& [conv, ps, pooled, ref, ref_arg] = r;
    for (simd::Level level : runnable_levels()) {
      std::vector<float> packed(conv3x3_channels_last_floats(s));
      conv3x3_pack_channels_last(s, w.data(), b.data(), packed.data());
      for (const float* cl :
           {static_cast<const float*>(nullptr), static_cast<const float*>(packed.data())}) {
        std::vector<float> y(pooled);
        std::vector<std::uint8_t> arg(pooled);
        std::vector<float> scratch(conv3x3_scratch_floats(s));
        // Without argmax (inference) the kernel takes another path: only the values to check.
        std::vector<float> y_no_arg(pooled);
        conv3x3_relu_maxpool_forward(s, k, x.data(), w.data(), b.data(), y_no_arg.data(), nullptr,
                                     scratch.data(), level, cl);
        conv3x3_relu_maxpool_forward(s, k, x.data(), w.data(), b.data(), y.data(), arg.data(),
                                     scratch.data(), level, cl);
        for (std::size_t i = 0; i < pooled; ++i) {
          ASSERT_NEAR(y_no_arg[i], ref[i], conv_abs_bound(s))
              << simd::level_name(level) << " no argmax, i=" << i;
        }
        for (std::size_t i = 0; i < pooled; ++i) {
          ASSERT_NEAR(y[i], ref[i], conv_abs_bound(s)) << simd::level_name(level) << " i=" << i;
          ASSERT_LT(arg[i], k * k);
          // Near-ties may pick another winner; the value at the chosen position must be the max.
          if (y[i] > 0.0f) {
            const int plane = static_cast<int>(i / (ps.out_h() * ps.out_w()));
            const int rem = static_cast<int>(i % (ps.out_h() * ps.out_w()));
            const int oy = rem / ps.out_w(), ox = rem % ps.out_w();
            const float at =
                conv[(std::size_t(plane) * s.h + oy * k + arg[i] / k) * s.w + ox * k + arg[i] % k];
            ASSERT_NEAR(at, ref[i], 2 * conv_abs_bound(s));
          }
        }
      }
    }
  }
}

// Integer inputs and weights make the conv outputs exact small integers, so windows hold ties
// in every relative position: the fused kernel must pick the reference's row-major first
// maximum wherever the gradient can flow (y > 0), and both the training and the inference pass
// the exact maxima, at every level (k = 4 takes AVX-512's 16-window groups where a row has 16
// windows or more, and the general pass for the rest).
TEST(ConvKernel, FusedReluMaxPoolTiesGoToTheRowMajorFirstMaximum) {
  TestRng rng(74);
  const std::vector<std::pair<Conv3x3Shape, int>> cases = {
      {{1, 2, 3, 8, 70}, 4}, {{2, 3, 5, 8, 130}, 4}, {{1, 4, 9, 13, 67}, 4},
      {{1, 2, 3, 9, 40}, 3}, {{1, 3, 2, 6, 37}, 2},  {{1, 4, 8, 60, 200}, 4}};
  auto grid = [&](std::size_t n, float lo, float hi) {
    auto v = rng.vec(n, lo, hi);
    for (float& e : v) {
      e = std::floor(e);
    }
    return v;
  };
  for (const auto& [s, k] : cases) {
    const auto x = grid(s.in_numel(), 0.0f, 3.0f);
    const auto w = grid(s.weight_numel(), -1.0f, 3.0f);
    const std::vector<float> b(s.cout, 0.0f);
    const ReluPoolReference r = relu_pool_reference(s, k, x, w, b);
    const auto& [conv, ps, pooled, ref, ref_arg] = r;
    std::size_t positive = 0;
    for (std::size_t i = 0; i < pooled; ++i) {
      positive += ref[i] > 0.0f ? 1 : 0;
    }
    EXPECT_GT(positive, pooled / 2) << "the case should test mostly live windows";
    for (simd::Level level : runnable_levels()) {
      std::vector<float> y(pooled), scratch(conv3x3_scratch_floats(s));
      std::vector<std::uint8_t> arg(pooled);
      conv3x3_relu_maxpool_forward(s, k, x.data(), w.data(), b.data(), y.data(), arg.data(),
                                   scratch.data(), level);
      std::vector<float> y_no_arg(pooled);  // inference: the max-only pass
      conv3x3_relu_maxpool_forward(s, k, x.data(), w.data(), b.data(), y_no_arg.data(), nullptr,
                                   scratch.data(), level);
      for (std::size_t i = 0; i < pooled; ++i) {
        ASSERT_EQ(y[i], ref[i]) << simd::level_name(level) << " k=" << k << " i=" << i;
        ASSERT_EQ(y_no_arg[i], ref[i]) << simd::level_name(level) << " k=" << k << " i=" << i;
        if (ref[i] > 0.0f) {
          ASSERT_EQ(arg[i], ref_arg[i]) << simd::level_name(level) << " k=" << k << " i=" << i;
        }
      }
    }
  }
}

TEST(ConvKernel, BackwardMatchesReferenceAtEveryLevel) {
  TestRng rng(3);
  for (const Conv3x3Shape& s : conv_shapes()) {
    const auto x = rng.vec(s.in_numel());
    const auto w = rng.vec(s.weight_numel());
    const auto dy = rng.vec(s.out_numel());
    const auto dx0 = rng.vec(s.in_numel());  // backward accumulates: start from non-zero
    std::vector<float> dx_ref = dx0, dw_ref(s.weight_numel(), 0.5f), db_ref(s.cout, 0.25f);
    conv3x3_backward_reference(s, x.data(), w.data(), dy.data(), dx_ref.data(), dw_ref.data(),
                               db_ref.data());
    const double pixels = double(s.n) * s.h * s.w;
    for (simd::Level level : runnable_levels()) {
      std::vector<float> dx = dx0, dw(s.weight_numel(), 0.5f), db(s.cout, 0.25f);
      std::vector<float> scratch(conv3x3_backward_scratch_floats(s));
      conv3x3_backward(s, x.data(), w.data(), dy.data(), dx.data(), dw.data(), db.data(),
                       scratch.data(), level);
      const double bx = accumulation_bound(9.0 * s.cout + 1, 9.0 * s.cout + 1.0);
      const double bw = accumulation_bound(pixels + 1, pixels + 1.0);
      for (std::size_t i = 0; i < dx.size(); ++i) {
        ASSERT_NEAR(dx[i], dx_ref[i], bx) << simd::level_name(level) << " dx " << i;
      }
      for (std::size_t i = 0; i < dw.size(); ++i) {
        ASSERT_NEAR(dw[i], dw_ref[i], bw) << simd::level_name(level) << " dw " << i;
      }
      for (int i = 0; i < s.cout; ++i) {
        ASSERT_NEAR(db[i], db_ref[i], bw) << simd::level_name(level) << " db " << i;
      }
      // Partial requests: only dx, only the parameters.
      std::vector<float> dx2 = dx0;
      conv3x3_backward(s, x.data(), w.data(), dy.data(), dx2.data(), nullptr, nullptr,
                       scratch.data(), level);
      for (std::size_t i = 0; i < dx.size(); ++i) {
        ASSERT_EQ(dx2[i], dx[i]);
      }
    }
  }
}

TEST(MaxPoolKernel, MatchesReferenceIncludingFloorModeAndArgmax) {
  TestRng rng(4);
  const std::vector<MaxPoolShape> shapes = {{1, 4, 4, 4},   {3, 9, 17, 4},  {2, 270 / 9, 61, 4},
                                            {1, 7, 300, 2}, {2, 10, 10, 3}, {1, 16, 16, 16}};
  for (const MaxPoolShape& s : shapes) {
    const auto x = rng.vec(std::size_t(s.planes) * s.h * s.w);
    const std::size_t n = std::size_t(s.planes) * s.out_h() * s.out_w();
    std::vector<float> ref(n);
    std::vector<std::uint8_t> ref_arg(n);
    maxpool_forward_reference(s, x.data(), ref.data(), ref_arg.data());
    for (simd::Level level : runnable_levels()) {
      std::vector<float> y(n);
      std::vector<std::uint8_t> arg(n);
      maxpool_forward(s, x.data(), y.data(), arg.data(), level);
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(y[i], ref[i]) << simd::level_name(level) << " i=" << i;  // max is exact
        ASSERT_EQ(arg[i], ref_arg[i]) << simd::level_name(level) << " i=" << i;
      }
    }
  }
}

TEST(MaxPoolKernel, TiesGoToTheFirstMaximumInRowMajorOrder) {
  const MaxPoolShape s{1, 4, 4, 4};
  std::vector<float> x(16, 1.0f);
  for (simd::Level level : runnable_levels()) {
    float y = 0;
    std::uint8_t arg = 99;
    maxpool_forward(s, x.data(), &y, &arg, level);
    EXPECT_EQ(arg, 0);
  }
}

// Values on a coarse grid so most windows hold ties in every relative position.
std::vector<float> tie_heavy(TestRng& rng, std::size_t n) {
  auto x = rng.vec(n, 0.0f, 4.0f);
  for (float& v : x) {
    v = std::floor(v);
  }
  return x;
}

const std::vector<MaxPoolShape>& pool_shapes() {
  static const std::vector<MaxPoolShape> shapes = {
      {1, 4, 4, 4},    {3, 9, 17, 4}, {2, 270 / 9, 61, 4}, {1, 7, 300, 2}, {2, 10, 10, 3},
      {1, 16, 16, 16}, {1, 5, 5, 1},  {2, 8, 263, 4},      {1, 3, 2, 2},   {1, 11, 70, 5}};
  return shapes;
}

TEST(MaxPoolKernel, TiedWindowsPickTheRowMajorFirstAtEveryLevel) {
  TestRng rng(41);
  for (const MaxPoolShape& s : pool_shapes()) {
    const auto x = tie_heavy(rng, std::size_t(s.planes) * s.h * s.w);
    const std::size_t n = std::size_t(s.planes) * s.out_h() * s.out_w();
    std::vector<float> ref(n);
    std::vector<std::uint8_t> ref_arg(n);
    maxpool_forward_reference(s, x.data(), ref.data(), ref_arg.data());
    for (simd::Level level : runnable_levels()) {
      std::vector<float> y(n);
      std::vector<std::uint8_t> arg(n);
      maxpool_forward(s, x.data(), y.data(), arg.data(), level);
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(y[i], ref[i]) << simd::level_name(level) << " i=" << i;
        ASSERT_EQ(arg[i], ref_arg[i]) << simd::level_name(level) << " k=" << s.k << " i=" << i;
      }
    }
  }
  // A tie between an earlier row in a later column and a later row in column 0.
  const MaxPoolShape s{1, 4, 4, 4};
  std::vector<float> x(16, 0.0f);
  x[2 * 4 + 0] = 1.0f;  // row 2, column 0
  x[0 * 4 + 3] = 1.0f;  // row 0, column 3: first in row-major order
  for (simd::Level level : runnable_levels()) {
    float y = 0;
    std::uint8_t arg = 99;
    maxpool_forward(s, x.data(), &y, &arg, level);
    EXPECT_EQ(arg, 3) << simd::level_name(level);
  }
}

TEST(MaxPoolKernel, BackwardIsBitIdenticalToReferenceScatter) {
  TestRng rng(42);
  for (const MaxPoolShape& s : pool_shapes()) {
    const std::size_t in = std::size_t(s.planes) * s.h * s.w;
    const auto x = tie_heavy(rng, in);
    const std::size_t n = std::size_t(s.planes) * s.out_h() * s.out_w();
    std::vector<float> y(n);
    std::vector<std::uint8_t> arg(n);
    maxpool_forward_reference(s, x.data(), y.data(), arg.data());
    const auto dy = rng.vec(n);
    // dx accumulates: start from nonzero values, some of them -0 (a +0 added would flip them).
    auto dx0 = rng.vec(in);
    for (std::size_t i = 0; i < in; i += 3) {
      dx0[i] = -0.0f;
    }
    auto ref = dx0;
    maxpool_backward_reference(s, dy.data(), arg.data(), ref.data());
    for (simd::Level level : runnable_levels()) {
      auto dx = dx0;
      maxpool_backward(s, dy.data(), arg.data(), dx.data(), level);
      for (std::size_t i = 0; i < in; ++i) {
        ASSERT_EQ(dx[i], ref[i]) << simd::level_name(level) << " k=" << s.k << " i=" << i;
        ASSERT_EQ(std::signbit(dx[i]), std::signbit(ref[i])) << simd::level_name(level);
      }
    }
  }
}

TEST(ElementwiseKernel, ReluAndConcatMatchReference) {
  TestRng rng(5);
  for (std::size_t n : {0u, 1u, 3u, 4u, 5u, 8u, 15u, 16u, 17u, 33u, 100u, 1027u}) {
    const auto x = rng.vec(n);
    const auto dy = rng.vec(n);
    std::vector<float> ref(n), ref_dx(n, 0.5f);
    relu_forward_reference(x.data(), ref.data(), n);
    relu_backward_reference(ref.data(), dy.data(), ref_dx.data(), n);
    for (simd::Level level : runnable_levels()) {
      std::vector<float> y(n), dx(n, 0.5f);
      relu_forward(x.data(), y.data(), n, level);
      relu_backward(y.data(), dy.data(), dx.data(), n, level);
      EXPECT_EQ(y, ref);
      EXPECT_EQ(dx, ref_dx);
    }
  }
  for (std::size_t na : {1u, 7u, 92u}) {
    for (std::size_t nb : {1u, 16u, 64u}) {
      const std::size_t rows = 3;
      const auto a = rng.vec(rows * na);
      const auto b = rng.vec(rows * nb);
      const auto g = rng.vec(rows * (na + nb));
      std::vector<float> ref(rows * (na + nb)), ref_da(rows * na, 1.0f), ref_db(rows * nb, 2.0f);
      concat_forward_reference(a.data(), na, b.data(), nb, ref.data(), rows);
      concat_backward_reference(g.data(), na, nb, ref_da.data(), ref_db.data(), rows);
      for (simd::Level level : runnable_levels()) {
        std::vector<float> y(rows * (na + nb)), da(rows * na, 1.0f), db(rows * nb, 2.0f);
        concat_forward(a.data(), na, b.data(), nb, y.data(), rows, level);
        concat_backward(g.data(), na, nb, da.data(), db.data(), rows, level);
        EXPECT_EQ(y, ref);
        EXPECT_EQ(da, ref_da);
        EXPECT_EQ(db, ref_db);
      }
    }
  }
}

TEST(LinearKernel, ForwardAndBackwardMatchReference) {
  TestRng rng(6);
  const std::vector<LinearShape> shapes = {{1, 1, 1},     {1, 128, 64}, {3, 5, 7},   {16, 33, 17},
                                           {1, 512, 256}, {2, 256, 4},  {4, 156, 9}, {1, 17, 3}};
  for (const LinearShape& s : shapes) {
    const auto x = rng.vec(std::size_t(s.n) * s.in);
    const auto w = rng.vec(std::size_t(s.out) * s.in);
    const auto b = rng.vec(s.out);
    const auto dy = rng.vec(std::size_t(s.n) * s.out);
    std::vector<float> ref(std::size_t(s.n) * s.out);
    linear_forward_reference(s, x.data(), w.data(), b.data(), ref.data());
    std::vector<float> rdx(x.size(), 0.1f), rdw(w.size(), 0.2f), rdb(b.size(), 0.3f);
    linear_backward_reference(s, x.data(), w.data(), dy.data(), rdx.data(), rdw.data(), rdb.data());
    for (simd::Level level : runnable_levels()) {
      for (bool relu : {false, true}) {
        std::vector<float> y(ref.size());
        linear_forward(s, x.data(), w.data(), b.data(), y.data(), relu, level);
        for (std::size_t i = 0; i < y.size(); ++i) {
          const float e = relu ? std::max(ref[i], 0.0f) : ref[i];
          ASSERT_NEAR(y[i], e, accumulation_bound(s.in + 1, s.in + 1.0));
        }
      }
      std::vector<float> dx(x.size(), 0.1f), dw(w.size(), 0.2f), db(b.size(), 0.3f);
      linear_backward(s, x.data(), w.data(), dy.data(), dx.data(), dw.data(), db.data(), level);
      for (std::size_t i = 0; i < dx.size(); ++i) {
        ASSERT_NEAR(dx[i], rdx[i], accumulation_bound(s.out + 1, s.out + 1.0));
      }
      for (std::size_t i = 0; i < dw.size(); ++i) {
        ASSERT_NEAR(dw[i], rdw[i], accumulation_bound(s.n + 1, s.n + 1.0));
      }
      for (std::size_t i = 0; i < db.size(); ++i) {
        ASSERT_NEAR(db[i], rdb[i], accumulation_bound(s.n + 1, s.n + 1.0));
      }
    }
  }
}

TEST(LstmKernel, FusedPackedForwardMatchesReference) {
  TestRng rng(7);
  const std::vector<LstmShape> shapes = {{1, 1, 1},   {1, 156, 32}, {3, 7, 5},  {5, 20, 17},
                                         {16, 9, 48}, {2, 33, 31},  {4, 64, 64}};
  for (const LstmShape& s : shapes) {
    const std::size_t H = std::size_t(s.hidden);
    const auto x = rng.vec(std::size_t(s.n) * s.in);
    const auto h = rng.vec(std::size_t(s.n) * H);
    const auto c = rng.vec(std::size_t(s.n) * H);
    const float bound = 1.0f / std::sqrt(static_cast<float>(s.hidden));
    const auto wi = rng.vec(4 * H * s.in, -bound, bound);
    const auto wh = rng.vec(4 * H * H, -bound, bound);
    const auto bi = rng.vec(4 * H, -bound, bound);
    const auto bh = rng.vec(4 * H, -bound, bound);
    std::vector<float> rh(s.n * H), rc(s.n * H), rg(s.n * 4 * H);
    lstm_forward_reference(s, x.data(), h.data(), c.data(), wi.data(), wh.data(), bi.data(),
                           bh.data(), rh.data(), rc.data(), rg.data());
    const LstmPacked p = lstm_pack(s, wi.data(), wh.data(), bi.data(), bh.data());
    // Pre-activations accumulate in+hidden+2 terms of |w x| <= bound; the activations are
    // 1-Lipschitz, plus a few ulps for the vector exp/tanh.
    const double tol = accumulation_bound(s.in + H + 2, bound * (s.in + H + 2.0)) * 2 + 2e-6;
    for (simd::Level level : runnable_levels()) {
      std::vector<float> oh(s.n * H), oc(s.n * H), og(s.n * 4 * H);
      lstm_forward(s, p, x.data(), h.data(), c.data(), oh.data(), oc.data(), og.data(), level);
      for (std::size_t i = 0; i < oh.size(); ++i) {
        ASSERT_NEAR(oh[i], rh[i], tol) << simd::level_name(level) << " h " << i;
        ASSERT_NEAR(oc[i], rc[i], tol) << simd::level_name(level) << " c " << i;
      }
      for (std::size_t i = 0; i < og.size(); ++i) {
        ASSERT_NEAR(og[i], rg[i], tol) << simd::level_name(level) << " gate " << i;
      }
    }
  }
}

// A random step (weights, inputs, state, output gradients) and its reference forward.
struct LstmCase {
  std::vector<float> x, h, c, wi, wh, bi, bh, gh, gc, co, gates;
};
LstmCase lstm_case(TestRng& rng, const LstmShape& s) {
  const std::size_t H = std::size_t(s.hidden), G = 4 * H, rows = std::size_t(s.n);
  LstmCase t{rng.vec(rows * s.in),
             rng.vec(rows * H),
             rng.vec(rows * H),
             rng.vec(G * s.in),
             rng.vec(G * H),
             rng.vec(G),
             rng.vec(G),
             rng.vec(rows * H),
             rng.vec(rows * H),
             {},
             {}};
  std::vector<float> ho(rows * H);
  t.co.resize(rows * H);
  t.gates.resize(rows * G);
  lstm_forward_reference(s, t.x.data(), t.h.data(), t.c.data(), t.wi.data(), t.wh.data(),
                         t.bi.data(), t.bh.data(), ho.data(), t.co.data(), t.gates.data());
  return t;
}

TEST(LstmKernel, BackwardMatchesReferenceAtEveryLevel) {
  TestRng rng(70);
  const std::vector<LstmShape> shapes = {{1, 1, 1},   {1, 156, 32}, {3, 7, 5},  {5, 20, 17},
                                         {16, 9, 48}, {2, 33, 31},  {7, 64, 64}};
  for (const LstmShape& s : shapes) {
    const std::size_t H = std::size_t(s.hidden), G = 4 * H;
    const LstmCase t = lstm_case(rng, s);
    const auto& [x, h, c, wi, wh, bi, bh, gh, gc, co, gates] = t;
    // Accumulating outputs start non-zero; dh_out or dc_out may be absent.
    for (int absent = 0; absent < 3; ++absent) {
      const float* dho = absent == 1 ? nullptr : gh.data();
      const float* dco = absent == 2 ? nullptr : gc.data();
      std::vector<float> rx(x.size(), 0.1f), rh(h.size(), 0.2f), rc(c.size(), 0.3f),
          rwi(wi.size(), 0.4f), rwh(wh.size(), 0.5f), rbi(G, 0.6f), rbh(G, 0.7f), rs(s.n * G);
      lstm_backward_reference(s, x.data(), h.data(), c.data(), wi.data(), wh.data(), gates.data(),
                              co.data(), dho, dco, rx.data(), rh.data(), rc.data(), rwi.data(),
                              rwh.data(), rbi.data(), rbh.data(), rs.data());
      // |dG| <= 1 + |dh| + |dc|: products of weights in [-1, 1] with it bound each term by ~3.
      const double bx = accumulation_bound(G + 1.0, 3.0 * G + 1.0);
      const double bp = accumulation_bound(s.n + 1.0, 3.0 * s.n + 1.0);
      for (simd::Level level : runnable_levels()) {
        std::vector<float> ex(x.size(), 0.1f), eh(h.size(), 0.2f), ec(c.size(), 0.3f),
            ewi(wi.size(), 0.4f), ewh(wh.size(), 0.5f), ebi(G, 0.6f), ebh(G, 0.7f);
        std::vector<float> scratch(lstm_backward_scratch_floats(s));
        lstm_backward(s, x.data(), h.data(), c.data(), wi.data(), wh.data(), gates.data(),
                      co.data(), dho, dco, ex.data(), eh.data(), ec.data(), ewi.data(), ewh.data(),
                      ebi.data(), ebh.data(), scratch.data(), level);
        const std::string at = std::string(simd::level_name(level)) + " n=" + std::to_string(s.n) +
                               " in=" + std::to_string(s.in) + " H=" + std::to_string(s.hidden);
        for (std::size_t i = 0; i < ex.size(); ++i) {
          ASSERT_NEAR(ex[i], rx[i], bx) << at << " dx " << i;
        }
        for (std::size_t i = 0; i < eh.size(); ++i) {
          ASSERT_NEAR(eh[i], rh[i], bx) << at << " dh " << i;
          ASSERT_NEAR(ec[i], rc[i], 1e-5) << at << " dc " << i;
        }
        for (std::size_t i = 0; i < ewi.size(); ++i) {
          ASSERT_NEAR(ewi[i], rwi[i], bp) << at << " dw_ih " << i;
        }
        for (std::size_t i = 0; i < ewh.size(); ++i) {
          ASSERT_NEAR(ewh[i], rwh[i], bp) << at << " dw_hh " << i;
        }
        for (std::size_t i = 0; i < G; ++i) {
          ASSERT_NEAR(ebi[i], rbi[i], bp) << at << " db_ih " << i;
          ASSERT_NEAR(ebh[i], rbh[i], bp) << at << " db_hh " << i;
        }
      }
    }
  }
}

TEST(LstmKernel, WeightGradientOfStackedStepsIsTheSumOverSteps) {
  // Training's split: per step the input gradients (gate gradients in place), then one
  // weight-gradient product over all steps' stacked rows = the sum of the per-step references.
  TestRng rng(71);
  const LstmShape step{3, 13, 21};
  const int steps = 5;
  const std::size_t H = std::size_t(step.hidden), G = 4 * H;
  const auto wi = rng.vec(G * step.in);
  const auto wh = rng.vec(G * H);
  const auto bi = rng.vec(G);
  const auto bh = rng.vec(G);
  const std::size_t rows = std::size_t(steps) * step.n;
  const auto x = rng.vec(rows * step.in);
  const auto h = rng.vec(rows * H);
  const auto c = rng.vec(rows * H);
  const auto gh = rng.vec(rows * H);
  std::vector<float> ho(rows * H), co(rows * H), gates(rows * G);
  const LstmShape all{static_cast<int>(rows), step.in, step.hidden};
  lstm_forward_reference(all, x.data(), h.data(), c.data(), wi.data(), wh.data(), bi.data(),
                         bh.data(), ho.data(), co.data(), gates.data());
  std::vector<float> rwi(wi.size()), rwh(wh.size()), rbi(G), rbh(G), rs(step.n * G);
  for (int t = 0; t < steps; ++t) {
    const std::size_t r0 = std::size_t(t) * step.n;
    lstm_backward_reference(step, x.data() + r0 * step.in, h.data() + r0 * H, c.data() + r0 * H,
                            wi.data(), wh.data(), gates.data() + r0 * G, co.data() + r0 * H,
                            gh.data() + r0 * H, nullptr, nullptr, nullptr, nullptr, rwi.data(),
                            rwh.data(), rbi.data(), rbh.data(), rs.data());
  }
  const double bp = accumulation_bound(rows + 1.0, 3.0 * rows + 1.0);
  for (simd::Level level : runnable_levels()) {
    std::vector<float> dg = gates;
    std::vector<float> scratch(lstm_backward_inputs_scratch_floats(step) +
                               lstm_backward_weights_scratch_floats(all));
    for (int t = 0; t < steps; ++t) {
      const std::size_t r0 = std::size_t(t) * step.n;
      lstm_backward_inputs(step, wi.data(), wh.data(), nullptr, c.data() + r0 * H,
                           dg.data() + r0 * G, co.data() + r0 * H, gh.data() + r0 * H, nullptr,
                           nullptr, nullptr, nullptr, scratch.data(), level);
    }
    std::vector<float> ewi(wi.size()), ewh(wh.size()), ebi(G), ebh(G);
    lstm_backward_weights(all, dg.data(), x.data(), h.data(), ewi.data(), ewh.data(), ebi.data(),
                          ebh.data(), scratch.data(), level);
    for (std::size_t i = 0; i < ewi.size(); ++i) {
      ASSERT_NEAR(ewi[i], rwi[i], bp) << simd::level_name(level) << " dw_ih " << i;
    }
    for (std::size_t i = 0; i < ewh.size(); ++i) {
      ASSERT_NEAR(ewh[i], rwh[i], bp) << simd::level_name(level) << " dw_hh " << i;
    }
    for (std::size_t i = 0; i < G; ++i) {
      ASSERT_NEAR(ebi[i], rbi[i], bp) << simd::level_name(level) << " db_ih " << i;
      ASSERT_NEAR(ebh[i], rbh[i], bp) << simd::level_name(level) << " db_hh " << i;
    }
  }
}

// A batch of one or two rows takes dx from the packed W_ih (lane-wise partial sums over the
// panels): it must equal dx = dG W_ih of the plain reference within the bound of a 4H-term sum,
// for hidden sizes that fill the last panel and sizes that do not; dh, dc and the gate
// gradients are the canonical path's, bit for bit.
TEST(LstmKernel, PackedInputGradientMatchesReference) {
  TestRng rng(73);
  const std::vector<LstmShape> shapes = {
      {1, 1, 1}, {1, 156, 40}, {2, 13, 21}, {1, 64, 64}, {2, 37, 50}};
  for (const LstmShape& s : shapes) {
    const std::size_t G = 4 * std::size_t(s.hidden);
    const LstmCase t = lstm_case(rng, s);
    const auto& [x, h, c, wi, wh, bi, bh, gh, gc, co, gates] = t;
    const LstmPacked p = lstm_pack(s, wi.data(), wh.data(), bi.data(), bh.data());
    const double bx = accumulation_bound(G + 1.0, 3.0 * G + 1.0);
    for (simd::Level level : runnable_levels()) {
      std::vector<float> scratch(lstm_backward_inputs_scratch_floats(s));
      // The canonical path: gate gradients, then dx from w_ih (Gemm).
      std::vector<float> dg_ref = gates, dx_ref(x.size(), 0.1f), dh_ref(h.size(), 0.2f),
                         dc_ref(c.size(), 0.3f);
      lstm_backward_inputs(s, wi.data(), wh.data(), nullptr, c.data(), dg_ref.data(), co.data(),
                           gh.data(), nullptr, dx_ref.data(), dh_ref.data(), dc_ref.data(),
                           scratch.data(), level);
      // dx = dG W_ih by the plain reference, from the same gate gradients.
      std::vector<float> rx(x.size(), 0.1f);
      gemm_accumulate_reference(GemmShape{s.n, s.in, static_cast<int>(G)}, dg_ref.data(), G, 1,
                                wi.data(), std::size_t(s.in), rx.data(), std::size_t(s.in));
      std::vector<float> dg = gates, dx(x.size(), 0.1f), dh(h.size(), 0.2f), dc(c.size(), 0.3f);
      lstm_backward_inputs(s, wi.data(), wh.data(), &p, c.data(), dg.data(), co.data(), gh.data(),
                           nullptr, dx.data(), dh.data(), dc.data(), scratch.data(), level);
      const std::string at = std::string(simd::level_name(level)) + " n=" + std::to_string(s.n) +
                             " in=" + std::to_string(s.in) + " H=" + std::to_string(s.hidden);
      for (std::size_t i = 0; i < dx.size(); ++i) {
        ASSERT_NEAR(dx[i], rx[i], bx) << at << " dx " << i;
      }
      ASSERT_EQ(dg, dg_ref) << at;
      ASSERT_EQ(dh, dh_ref) << at;
      ASSERT_EQ(dc, dc_ref) << at;
    }
  }
}

// C [m][ldc] after a product: its first n columns within tol of ref, the rest (past column n)
// as they were, `before`.
void expect_product(const float* c, const std::vector<float>& ref, const std::vector<float>& before,
                    const GemmShape& s, std::size_t ldc, double tol, const std::string& what) {
  for (int i = 0; i < s.m; ++i) {
    for (std::size_t j = 0; j < ldc; ++j) {
      const std::size_t at = std::size_t(i) * ldc + j;
      if (j < std::size_t(s.n)) {
        ASSERT_NEAR(c[at], ref[at], tol)
            << what << " m=" << s.m << " n=" << s.n << " depth=" << s.depth << " " << i << "," << j;
      } else {
        ASSERT_EQ(c[at], before[at]) << what << ": wrote past column n";
      }
    }
  }
}

// gemm_store must write every element of C from the product alone: C starts as NaN, which any
// read of the old contents would carry into the result. Rows of C both unaligned and 64-byte
// aligned (where whole vectors take streaming stores).
TEST(GemmKernel, StoreWritesEveryElementWithoutReadingC) {
  TestRng rng(73);
  const std::vector<GemmShape> shapes = {{1, 1, 1},  {1, 156, 2048}, {16, 156, 64}, {7, 33, 5},
                                         {6, 64, 2}, {5, 17, 1},     {13, 48, 31},  {1, 20, 7},
                                         {3, 9, 0},  {2048, 40, 16}, {50, 512, 16}};
  for (const GemmShape& s : shapes) {
    for (bool aligned : {false, true}) {
      const std::size_t lda = std::size_t(s.m) + 3, ldb = std::size_t(s.n) + 2;
      const std::size_t ldc = aligned ? (std::size_t(s.n) + 15) / 16 * 16 : std::size_t(s.n) + 5;
      const auto a = rng.vec(lda * std::max(1, s.depth));
      const auto b = rng.vec(ldb * std::max(1, s.depth));
      std::vector<float> ref(ldc * s.m, 0.0f);
      gemm_accumulate_reference(s, a.data(), 1, lda, b.data(), ldb, ref.data(), ldc);
      const double tol = accumulation_bound(s.depth + 1.0, s.depth + 1.0);
      for (simd::Level level : runnable_levels()) {
        // NaN where the product goes, -7 past column n (which must stay).
        std::vector<float> before(ldc * s.m, std::numeric_limits<float>::quiet_NaN());
        for (int i = 0; i < s.m; ++i) {
          for (std::size_t j = std::size_t(s.n); j < ldc; ++j) {
            before[std::size_t(i) * ldc + j] = -7.0f;
          }
        }
        AlignedFloats buffer = aligned_alloc_floats(ldc * s.m);
        float* c = buffer.get();
        std::copy(before.begin(), before.end(), c);
        std::vector<float> scratch(gemm_scratch_floats(s));
        gemm_store(s, a.data(), 1, lda, b.data(), ldb, c, ldc, scratch.data(), level);
        ASSERT_NO_FATAL_FAILURE(expect_product(
            c, ref, before, s, ldc, tol,
            std::string(simd::level_name(level)) + " aligned=" + std::to_string(aligned)));
      }
    }
  }
}

TEST(GemmKernel, MatchesReferenceForBothLayoutsOfA) {
  TestRng rng(72);
  // Remainders of every register tile (rows 1..7, columns around each lane count) and depths.
  const std::vector<GemmShape> shapes = {{1, 1, 1},    {1, 156, 2048}, {16, 156, 64}, {7, 33, 5},
                                         {6, 64, 3},   {5, 17, 9},     {13, 48, 31},  {2, 3, 1},
                                         {64, 512, 8}, {25, 100, 40}};
  for (const GemmShape& s : shapes) {
    for (bool transposed : {false, true}) {
      // A(i, k): row-major [m][depth] or stored transposed [depth][m] (with padding in lda).
      const std::size_t lda = transposed ? std::size_t(s.m) + 3 : std::size_t(s.depth) + 1;
      const std::size_t a_row = transposed ? 1 : lda, a_col = transposed ? lda : 1;
      const std::size_t ldb = std::size_t(s.n) + 2, ldc = std::size_t(s.n) + 5;
      const auto a = rng.vec(lda * (transposed ? s.depth : s.m));
      const auto b = rng.vec(ldb * s.depth);
      const auto c0 = rng.vec(ldc * s.m);
      auto ref = c0;
      gemm_accumulate_reference(s, a.data(), a_row, a_col, b.data(), ldb, ref.data(), ldc);
      const double tol = accumulation_bound(s.depth + 1.0, s.depth + 1.0);
      for (simd::Level level : runnable_levels()) {
        auto c = c0;
        std::vector<float> scratch(gemm_scratch_floats(s));
        gemm_accumulate(s, a.data(), a_row, a_col, b.data(), ldb, c.data(), ldc, scratch.data(),
                        level);
        ASSERT_NO_FATAL_FAILURE(expect_product(
            c.data(), ref, c0, s, ldc, tol,
            std::string(simd::level_name(level)) + " transposed=" + std::to_string(transposed)));
      }
    }
  }
}

TEST(ConvKernel, FusedReluMaxPoolBackwardMatchesReference) {
  TestRng rng(73);
  std::vector<std::pair<Conv3x3Shape, int>> cases = {
      {{1, 3, 5, 8, 8}, 4},
      {{2, 4, 8, 9, 17}, 4},
      {{1, 2, 3, 7, 33}, 2},
      {{1, 5, 9, 12, 20}, 3},
      {{1, 1, 1, 4, 4}, 4},
      {{1, 8, 16, 16, 30}, 4},
      {{2, 7, 33, 4, 7}, 4},
      {{1, 3, 40, 9, 11}, 2},
      {{1, 32, 64, 4, 7}, 4},
      {{1, 2, 2, 5, 5}, 1},
      {{1, 4, 8, 9, 70}, 4},
      {{1, 3, 4, 9, 90}, 4},
      // Eight channels (summed channels-last at AVX-512): bands that overlap by two rows, rows
      // below the last window, columns past the last 8-column block, one pixel per window.
      {{2, 8, 5, 19, 43}, 3},
      {{1, 8, 6, 13, 21}, 2},
      {{1, 8, 4, 6, 11}, 1},
      {{1, 8, 16, 35, 64}, 4},
  };
  if (!testing::light_mode()) {
    cases.push_back({{2, 4, 8, 27, 48}, 4});
  }
  for (const auto& [s, k] : cases) {
    const auto x = rng.vec(s.in_numel());
    const auto w = rng.vec(s.weight_numel());
    auto b = rng.vec(s.cout, -0.2f, 0.2f);
    b[0] = -2.0f;  // a mostly dead channel: windows with y = 0 among the live ones
    const MaxPoolShape ps{s.n * s.cout, s.h, s.w, k};
    const std::size_t pooled = std::size_t(ps.planes) * ps.out_h() * ps.out_w();
    std::vector<float> y(pooled);
    std::vector<std::uint8_t> arg(pooled);
    std::vector<float> fwd_scratch(conv3x3_scratch_floats(s));
    conv3x3_relu_maxpool_forward(s, k, x.data(), w.data(), b.data(), y.data(), arg.data(),
                                 fwd_scratch.data());
    auto dy = rng.vec(pooled);
    for (std::size_t i = 0; i < pooled; i += 5) {
      dy[i] = 0.0f;  // live windows without a gradient
    }
    const auto dx0 = rng.vec(s.in_numel());
    std::vector<float> rdx = dx0, rdw(s.weight_numel(), 0.5f), rdb(s.cout, 0.25f);
    conv3x3_relu_maxpool_backward_reference(s, k, x.data(), w.data(), y.data(), dy.data(),
                                            arg.data(), rdx.data(), rdw.data(), rdb.data());
    std::vector<float> scratch(conv3x3_relu_maxpool_backward_scratch_floats(s));
    // Every level sums each weight gradient's terms in the same order (the 4-channel AVX-512
    // path from a channels-last copy included), so dweight is the same, bit for bit, at every
    // level with a fused multiply-add (SSE2 rounds the product first); the first such level's
    // is kept to compare with.
    std::vector<float> first_dw;
    for (simd::Level level : runnable_levels()) {
      for (bool with_dx : {true, false}) {
        SCOPED_TRACE(std::string(simd::level_name(level)) + (with_dx ? " with dx" : " no dx"));
        std::vector<float> dx = dx0, dw(s.weight_numel(), 0.5f), db(s.cout, 0.25f);
        conv3x3_relu_maxpool_backward(s, k, x.data(), w.data(), y.data(), dy.data(), arg.data(),
                                      with_dx ? dx.data() : nullptr, dw.data(), db.data(),
                                      scratch.data(), level);
        // dx: at most 9 * cout terms; dweight and dbias: one term per window of the batch.
        const double bx = accumulation_bound(9.0 * s.cout + 1, 9.0 * s.cout + 1.0);
        const double bw = accumulation_bound(pooled + 1.0, pooled + 1.0);
        for (std::size_t i = 0; i < dx.size(); ++i) {
          ASSERT_NEAR(dx[i], with_dx ? rdx[i] : dx0[i], bx) << "dx " << i << " k=" << k;
        }
        for (std::size_t i = 0; i < dw.size(); ++i) {
          ASSERT_NEAR(dw[i], rdw[i], bw) << "dw " << i << " cin=" << s.cin << " k=" << k;
        }
        for (int i = 0; i < s.cout; ++i) {
          ASSERT_NEAR(db[i], rdb[i], bw) << "db " << i;
        }
        if (level == simd::Level::kSse2) {
          continue;
        }
        if (first_dw.empty()) {
          first_dw = dw;
        }
        for (std::size_t i = 0; i < dw.size(); ++i) {
          ASSERT_EQ(dw[i], first_dw[i]) << "dw " << i << " cin=" << s.cin << " k=" << k;
        }
      }
    }
  }
}

TEST(Quaternion, NormalizeIsIdentityBelowThreshold) {
  const float q[8] = {0.0f, 3.0f, 0.0f, 4.0f, 1e-8f, 0.0f, 0.0f, 0.0f};
  for (simd::Level level : runnable_levels()) {
    float y[8], yr[8];
    quat_normalize_forward_reference(q, yr, 2);
    quat_normalize_forward(q, y, 2, level);
    for (const float* out : {static_cast<const float*>(yr), static_cast<const float*>(y)}) {
      EXPECT_FLOAT_EQ(out[1], 0.6f);
      EXPECT_FLOAT_EQ(out[3], 0.8f);
      EXPECT_EQ(out[4], 1e-8f);
    }
  }
}

// Rows of every kind: O(1), tiny but above the threshold, large, exactly zero, and below the
// threshold (returned unchanged, gradient passed through unchanged).
std::vector<float> quaternion_rows(TestRng& rng, std::size_t rows) {
  std::vector<float> q = rng.vec(4 * rows);
  const float scales[] = {1.0f, 1e-5f, 3e3f, 0.0f, 1e-7f, 0.5f, 2e-6f};
  for (std::size_t r = 0; r < rows; ++r) {
    for (int i = 0; i < 4; ++i) {
      q[4 * r + i] *= scales[r % 7];
    }
  }
  return q;
}

double quat_norm(const float* q) {
  return std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] +
                   double(q[3]) * q[3]);
}

TEST(Quaternion, NormalizeKernelMatchesReferenceAtEveryLevel) {
  TestRng rng(43);
  for (std::size_t rows : {0u, 1u, 2u, 3u, 4u, 5u, 7u, 8u, 9u, 15u, 16u, 17u, 33u, 50u}) {
    const auto q = quaternion_rows(rng, rows);
    const auto g = rng.vec(4 * rows);
    const auto dq0 = rng.vec(4 * rows);
    std::vector<float> yr(4 * rows), dqr = dq0;
    quat_normalize_forward_reference(q.data(), yr.data(), rows);
    quat_normalize_backward_reference(q.data(), g.data(), dqr.data(), rows);
    for (simd::Level level : runnable_levels()) {
      std::vector<float> y(4 * rows), dq = dq0;
      quat_normalize_forward(q.data(), y.data(), rows, level);
      quat_normalize_backward(q.data(), g.data(), dq.data(), rows, level);
      for (std::size_t r = 0; r < rows; ++r) {
        const double norm = quat_norm(&q[4 * r]);
        if (std::fabs(norm - kQuatNormEpsilon) < 1e-4 * kQuatNormEpsilon) {
          continue;  // float and double may round to opposite sides of the threshold
        }
        const bool below = norm < kQuatNormEpsilon;
        double gsum = 0.0;
        for (int i = 0; i < 4; ++i) {
          gsum += std::fabs(g[4 * r + i]);
        }
        for (int i = 0; i < 4; ++i) {
          const std::size_t k = 4 * r + i;
          if (below) {  // the identity, exactly
            ASSERT_EQ(y[k], q[k]) << simd::level_name(level) << " row " << r;
            ASSERT_EQ(dq[k], dq0[k] + g[k]) << simd::level_name(level) << " row " << r;
            continue;
          }
          // |y| <= 1: a few float roundings of the norm and the division.
          ASSERT_NEAR(y[k], yr[k], 8 * 0x1p-24) << simd::level_name(level) << " row " << r;
          // (g - y (y.g)) / |q|: roundings relative to the terms' magnitudes, then the sum.
          const double tol = 16 * 0x1p-24 * (2 * gsum / norm + std::fabs(dq0[k]));
          ASSERT_NEAR(dq[k], dqr[k], tol) << simd::level_name(level) << " row " << r;
        }
      }
    }
  }
}

}  // namespace
}  // namespace dvs::engine::ops
