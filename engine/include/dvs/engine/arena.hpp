#pragma once

#include <cstddef>
#include <vector>

#include "dvs/engine/tensor.hpp"

namespace dvs::engine {

// A bump allocator for the buffers of one step (activations, scratch, gradients). reset() makes
// all of it reusable without freeing; after a reset that followed growth, the arena consolidates
// into one block large enough for the whole previous step, so a repeated step of the same shape
// allocates nothing from the second time on.
class Arena {
 public:
  explicit Arena(std::size_t initial_floats = 0);

  // `count` floats, 64-byte aligned, NOT initialised.
  float* alloc(std::size_t count);
  // Same, zero-filled.
  float* alloc_zeroed(std::size_t count);
  template <class T>
  T* alloc_as(std::size_t count) {
    static_assert(alignof(T) <= kTensorAlignment);
    return reinterpret_cast<T*>(alloc((count * sizeof(T) + sizeof(float) - 1) / sizeof(float)));
  }

  void reset();
  // Floats handed out since the last reset (rounded up to the alignment).
  std::size_t used_floats() const { return used_; }
  // High-water mark of used_floats() over the arena's life.
  std::size_t peak_floats() const { return peak_; }
  std::size_t capacity_floats() const;

 private:
  struct Block {
    AlignedFloats data;
    std::size_t size = 0;
    std::size_t top = 0;
  };
  std::vector<Block> blocks_;
  std::size_t current_ = 0;
  std::size_t used_ = 0;
  std::size_t peak_ = 0;
};

}  // namespace dvs::engine
