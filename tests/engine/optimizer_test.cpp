#include <gtest/gtest.h>

#include <cmath>

#include "dvs/engine/optim/optimizers.hpp"

namespace dvs::engine::optim {
namespace {

// One scalar parameter with value w and gradient g.
Parameter scalar(float w, float g) {
  Parameter p("p", Shape({1}));
  p.value[0] = w;
  p.grad()[0] = g;
  return p;
}

TEST(Adam, FirstStepsMatchHandComputedPyTorchRule) {
  Parameter p = scalar(1.0f, 0.5f);
  Adam adam({&p}, {0.1f, 0.9f, 0.999f, 1e-8f, 0.0f, false});
  adam.step();
  // Step 1: m_hat = g, v_hat = g^2, so the update is lr * sign(g).
  EXPECT_NEAR(p.value[0], 0.9f, 1e-6);
  p.grad()[0] = -0.25f;
  adam.step();
  const double m = 0.9 * 0.05 + 0.1 * -0.25, v = 0.999 * 0.00025 + 0.001 * 0.0625;
  const double expect = 0.9 - 0.1 * (m / (1 - 0.81)) / (std::sqrt(v / (1 - 0.998001)) + 1e-8);
  EXPECT_NEAR(p.value[0], expect, 1e-6);
  EXPECT_EQ(p.version, 2u);
}

TEST(Adam, CoupledDecayEntersTheMomentsDecoupledDoesNot) {
  Parameter a = scalar(2.0f, 0.0f), w = scalar(2.0f, 0.0f);
  Adam coupled({&a}, {0.1f, 0.9f, 0.999f, 1e-8f, 0.5f, false});
  Adam decoupled({&w}, {0.1f, 0.9f, 0.999f, 1e-8f, 0.5f, true});
  coupled.step();
  decoupled.step();
  // Coupled: g = 0 + 0.5 * 2 = 1, a normalised step of lr.
  EXPECT_NEAR(a.value[0], 1.9f, 1e-6);
  // Decoupled: w *= (1 - lr wd), and the zero gradient moves nothing else.
  EXPECT_NEAR(w.value[0], 2.0f * (1 - 0.05f), 1e-6);
}

TEST(Sgd, MomentumFollowsPyTorchRule) {
  Parameter p = scalar(1.0f, 1.0f);
  Sgd sgd({&p}, {0.1f, 0.9f, 0.0f});
  sgd.step();  // b = 1
  EXPECT_NEAR(p.value[0], 0.9f, 1e-6);
  sgd.step();  // b = 1.9
  EXPECT_NEAR(p.value[0], 0.9f - 0.19f, 1e-6);
}

TEST(Optimizers, MinimiseAQuadratic) {
  for (int kind = 0; kind < 3; ++kind) {
    Parameter p("p", Shape({3}));
    p.value[0] = 3;
    p.value[1] = -2;
    p.value[2] = 1;
    Adam adam({&p}, {0.05f, 0.9f, 0.999f, 1e-8f, 0.0f, kind == 1});
    Sgd sgd({&p}, {0.05f, 0.5f, 0.0f});
    for (int it = 0; it < 400; ++it) {
      for (int i = 0; i < 3; ++i) {
        p.grad()[i] = 2 * (p.value[i] - 0.5f);  // d/dw (w - 0.5)^2
      }
      kind == 2 ? sgd.step() : adam.step();
    }
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(p.value[i], 0.5f, 2e-2) << kind;
    }
  }
}

TEST(ClipGradNorm, ScalesOnlyAboveTheLimit) {
  Parameter a = scalar(0, 3.0f), b = scalar(0, 4.0f);
  EXPECT_NEAR(clip_grad_norm({&a, &b}, 10.0), 5.0, 1e-12);
  EXPECT_EQ(a.grad()[0], 3.0f);
  EXPECT_NEAR(clip_grad_norm({&a, &b}, 1.0), 5.0, 1e-12);
  EXPECT_NEAR(a.grad()[0], 0.6f, 1e-7);
  EXPECT_NEAR(b.grad()[0], 0.8f, 1e-7);
}

}  // namespace
}  // namespace dvs::engine::optim
