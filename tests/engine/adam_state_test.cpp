// Adam's exposed state: saved after some steps and restored into a fresh optimizer, the run
// continues with the same bits as one never interrupted; a state of the wrong shape is refused
// with a message naming the parameter and leaves the optimizer as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "dvs/engine/optim/optimizers.hpp"

namespace dvs::engine::optim {
namespace {

struct Model {
  Parameter a{"a", Shape({3, 5})};
  Parameter b{"b", Shape({7})};
  Model() {
    for (std::int64_t i = 0; i < a.value.numel(); ++i)
      a.value[i] = std::sin(0.7f * static_cast<float>(i)) * 0.5f;
    for (std::int64_t i = 0; i < b.value.numel(); ++i)
      b.value[i] = std::cos(1.3f * static_cast<float>(i));
  }
  std::vector<Parameter*> params() { return {&a, &b}; }
  // A gradient that depends on the weights and the step, so the moments matter.
  void set_grad(int step) {
    for (Parameter* p : params())
      for (std::int64_t i = 0; i < p->value.numel(); ++i)
        p->grad()[i] = p->value[i] * p->value[i] - 0.2f + 0.05f * std::sin(float(step + i));
  }
  std::vector<float> weights() const {
    std::vector<float> w(a.value.data(), a.value.data() + a.value.numel());
    w.insert(w.end(), b.value.data(), b.value.data() + b.value.numel());
    return w;
  }
};

bool same_bits(const std::vector<float>& x, const std::vector<float>& y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
}

const AdamOptions kOptions{0.01f, 0.9f, 0.999f, 1e-8f, 1e-3f, false};

TEST(AdamState, RestoredIntoAFreshOptimizerContinuesBitIdentically) {
  for (const bool decoupled : {false, true}) {
    AdamOptions o = kOptions;
    o.decoupled = decoupled;
    Model straight, resumed;
    Adam full(straight.params(), o);
    Adam first_half(resumed.params(), o);
    for (int s = 0; s < 7; ++s) {
      straight.set_grad(s);
      full.step();
      resumed.set_grad(s);
      first_half.step();
    }
    const AdamState saved = first_half.state();
    EXPECT_EQ(saved.steps, 7);
    ASSERT_EQ(saved.first_moment.size(), 2u);
    EXPECT_EQ(saved.first_moment[0].size(), 15u);
    EXPECT_EQ(saved.second_moment[1].size(), 7u);

    Adam second_half(resumed.params(), o);  // fresh: zero moments, step 0
    second_half.restore(saved);
    EXPECT_EQ(second_half.steps(), 7);
    for (int s = 7; s < 15; ++s) {
      straight.set_grad(s);
      full.step();
      resumed.set_grad(s);
      second_half.step();
    }
    EXPECT_TRUE(same_bits(straight.weights(), resumed.weights())) << decoupled;
    const AdamState a = full.state(), b = second_half.state();
    EXPECT_EQ(a.steps, b.steps);
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_TRUE(same_bits(a.first_moment[k], b.first_moment[k])) << k;
      EXPECT_TRUE(same_bits(a.second_moment[k], b.second_moment[k])) << k;
    }
  }
}

TEST(AdamState, WithoutTheStateAFreshOptimizerDiverges) {
  // The check above can fail: dropping the moments changes the continuation.
  Model straight, restarted;
  Adam full(straight.params(), kOptions);
  Adam first(restarted.params(), kOptions);
  for (int s = 0; s < 5; ++s) {
    straight.set_grad(s);
    full.step();
    restarted.set_grad(s);
    first.step();
  }
  Adam fresh(restarted.params(), kOptions);
  straight.set_grad(5);
  full.step();
  restarted.set_grad(5);
  fresh.step();
  EXPECT_FALSE(same_bits(straight.weights(), restarted.weights()));
}

std::string restore_error(Adam& adam, const AdamState& s) {
  try {
    adam.restore(s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(AdamState, RefusesAMisshapenStateAndKeepsItsOwn) {
  Model m;
  Adam adam(m.params(), kOptions);
  m.set_grad(0);
  adam.step();
  const AdamState before = adam.state();

  AdamState fewer = before;
  fewer.first_moment.pop_back();
  fewer.second_moment.pop_back();
  EXPECT_NE(restore_error(adam, fewer).find("1 first and 1 second moments"), std::string::npos);
  EXPECT_NE(restore_error(adam, fewer).find("2 parameters"), std::string::npos);

  AdamState short_b = before;
  short_b.first_moment[0][0] = 42.0f;  // would be visible if a partial restore happened
  short_b.second_moment[1].resize(6);
  const std::string msg = restore_error(adam, short_b);
  EXPECT_NE(msg.find("parameter 1 (b, [7])"), std::string::npos) << msg;
  EXPECT_NE(msg.find("has 7 weights"), std::string::npos) << msg;
  EXPECT_NE(msg.find("second moment in the state 6"), std::string::npos) << msg;

  AdamState negative = before;
  negative.steps = -1;
  EXPECT_NE(restore_error(adam, negative).find("negative step count"), std::string::npos);

  const AdamState after = adam.state();
  EXPECT_EQ(after.steps, before.steps);
  EXPECT_TRUE(same_bits(after.first_moment[0], before.first_moment[0]));
  EXPECT_TRUE(same_bits(after.second_moment[1], before.second_moment[1]));
}

}  // namespace
}  // namespace dvs::engine::optim
