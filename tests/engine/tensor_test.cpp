#include <gtest/gtest.h>

#include <cstdint>

#include "dvs/engine/arena.hpp"
#include "dvs/engine/tensor.hpp"

namespace dvs::engine {
namespace {

bool aligned(const void* p) {
  return reinterpret_cast<std::uintptr_t>(p) % kTensorAlignment == 0;
}

TEST(Tensor, ShapeLayoutAndAlignment) {
  Tensor t(Shape::nchw(2, 3, 5, 7));
  EXPECT_EQ(t.numel(), 210);
  EXPECT_EQ(t.shape().layout, Layout::kNCHW);
  EXPECT_EQ(t.shape().to_string(), "[2,3,5,7]");
  EXPECT_TRUE(aligned(t.data()));
  EXPECT_EQ(t[209], 0.0f);  // zero-filled
  t.fill(2.0f);
  Tensor c = t.clone();
  EXPECT_NE(c.data(), t.data());
  EXPECT_EQ(c[100], 2.0f);
  EXPECT_THROW(Shape({1, 2, 3, 4, 5}), std::invalid_argument);
  EXPECT_THROW(Shape({1, -2}), std::invalid_argument);
  EXPECT_THROW(Shape({1, 2}, Layout::kNCHW), std::invalid_argument);
}

TEST(Arena, AlignedReusedAndConsolidatedAfterGrowth) {
  Arena arena(64);
  float* a = arena.alloc(3);
  float* b = arena.alloc(100);
  EXPECT_TRUE(aligned(a));
  EXPECT_TRUE(aligned(b));
  EXPECT_GE(b - a, 16);
  float* big = arena.alloc(1 << 20);  // forces a second block
  EXPECT_TRUE(aligned(big));
  const std::size_t used = arena.used_floats();
  arena.reset();
  EXPECT_EQ(arena.used_floats(), 0u);
  EXPECT_GE(arena.capacity_floats(), used);
  // The same sequence now fits in the one consolidated block.
  const std::size_t cap = arena.capacity_floats();
  arena.alloc(3);
  arena.alloc(100);
  arena.alloc(1 << 20);
  EXPECT_EQ(arena.capacity_floats(), cap);
  float* z = arena.alloc_zeroed(10);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(z[i], 0.0f);
  }
}

}  // namespace
}  // namespace dvs::engine
