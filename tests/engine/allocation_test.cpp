// A batch-1 inference step of the full design network allocates nothing once warm. This binary
// replaces the global operator new/delete to count heap allocations (test-only state).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#include "dvs/engine/autodiff/tape.hpp"
#include "dvs/engine/nn/network.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// GCC (at -O1, the sanitizer build) inlines these deletes into callers whose pointer came from
// `new` and reports free() on it as a mismatch; here `new` is the malloc below, so it is not.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop

namespace dvs::engine::nn {
namespace {

TEST(Allocation, InferenceStepAtBatchOneAllocatesNothingAfterWarmUp) {
  const NetworkConfig config;  // the design network, 4x270x480 input
  Network net(config);
  net.init(1);
  std::vector<float> flow(std::size_t(config.in_channels) * config.in_h * config.in_w, 0.1f);
  std::vector<float> poses(config.pose_features, 0.2f);
  // The recurrent state lives outside the per-step tape, in caller-owned buffers.
  std::vector<std::vector<float>> h, c;
  for (int hidden : config.lstm_hidden) {
    h.emplace_back(hidden, 0.0f);
    c.emplace_back(hidden, 0.0f);
  }
  Tape tape(false);
  float q[4] = {0, 0, 0, 0};
  Network::State state;  // reused: clear() keeps its capacity
  auto step = [&] {
    tape.clear();
    state.clear();
    for (std::size_t i = 0; i < h.size(); ++i) {
      const Shape s = Shape::nc(1, static_cast<std::int64_t>(h[i].size()));
      state.push_back({tape.constant(h[i].data(), s), tape.constant(c[i].data(), s)});
    }
    const Var out =
        net.step(tape, tape.constant(flow.data(), Shape::nchw(1, 4, 270, 480)),
                 tape.constant(poses.data(), Shape::nc(1, config.pose_features)), state);
    for (std::size_t i = 0; i < h.size(); ++i) {
      std::memcpy(h[i].data(), tape.data(state[i].h), h[i].size() * sizeof(float));
      std::memcpy(c[i].data(), tape.data(state[i].c), c[i].size() * sizeof(float));
    }
    std::memcpy(q, tape.data(out), sizeof(q));
  };
  step();
  step();
  const long before = g_allocations.load();
  for (int i = 0; i < 3; ++i) {
    step();
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0) << "heap allocations in 3 warm inference steps";
  EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0f, 1e-5f);
  // The counter is live: a vector allocates.
  std::vector<int>* probe = new std::vector<int>(10);
  delete probe;
  EXPECT_GE(g_allocations.load() - after, 2);
}

}  // namespace
}  // namespace dvs::engine::nn
