#include "dvs/engine/arena.hpp"

#include <algorithm>
#include <cstring>

namespace dvs::engine {
namespace {
constexpr std::size_t kAlignFloats = kTensorAlignment / sizeof(float);
constexpr std::size_t kMinBlockFloats = std::size_t{1} << 18;  // 1 MiB

std::size_t round_up(std::size_t n) {
  return (n + kAlignFloats - 1) / kAlignFloats * kAlignFloats;
}
}  // namespace

Arena::Arena(std::size_t initial_floats) {
  if (initial_floats > 0) {
    const std::size_t size = round_up(initial_floats);
    blocks_.push_back(Block{aligned_alloc_floats_uninitialized(size), size, 0});
  }
}

float* Arena::alloc(std::size_t count) {
  const std::size_t n = round_up(std::max<std::size_t>(count, 1));
  while (current_ < blocks_.size() && blocks_[current_].top + n > blocks_[current_].size) {
    ++current_;
  }
  if (current_ == blocks_.size()) {
    const std::size_t size = std::max(n, std::max(kMinBlockFloats, capacity_floats()));
    blocks_.push_back(Block{aligned_alloc_floats_uninitialized(size), size, 0});
  }
  Block& b = blocks_[current_];
  float* p = b.data.get() + b.top;
  b.top += n;
  used_ += n;
  peak_ = std::max(peak_, used_);
  return p;
}

float* Arena::alloc_zeroed(std::size_t count) {
  float* p = alloc(count);
  std::memset(p, 0, count * sizeof(float));
  return p;
}

void Arena::reset() {
  if (blocks_.size() > 1) {
    // Grow into a single block holding everything the last step needed, so the next identical
    // step never reaches the end of it.
    const std::size_t size = round_up(std::max(peak_, capacity_floats()));
    blocks_.clear();
    blocks_.push_back(Block{aligned_alloc_floats_uninitialized(size), size, 0});
  }
  for (Block& b : blocks_) {
    b.top = 0;
  }
  current_ = 0;
  used_ = 0;
}

std::size_t Arena::capacity_floats() const {
  std::size_t total = 0;
  for (const Block& b : blocks_) {
    total += b.size;
  }
  return total;
}

}  // namespace dvs::engine
