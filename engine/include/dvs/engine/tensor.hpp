#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>

namespace dvs::engine {

// Every buffer the engine hands out starts on a 64-byte boundary (one cache line, one AVX-512
// register), so kernels may use aligned loads at the start of a row.
inline constexpr std::size_t kTensorAlignment = 64;

// The layout of a tensor's dimensions. Kernels read the layout they document; nothing converts
// between layouts behind a caller's back.
enum class Layout : std::uint8_t {
  kNCHW,  // rank 4: batch, channel, row, column
  kNC,    // rank 2: batch, feature
  kFlat,  // any rank, row-major, no meaning attached to the axes
};

// Up to 4 dimensions, row-major (the last dimension is contiguous).
struct Shape {
  std::array<std::int64_t, 4> dims{1, 1, 1, 1};
  int rank = 0;
  Layout layout = Layout::kFlat;

  Shape() = default;
  Shape(std::initializer_list<std::int64_t> d, Layout l = Layout::kFlat);
  static Shape nchw(std::int64_t n, std::int64_t c, std::int64_t h, std::int64_t w) {
    return Shape({n, c, h, w}, Layout::kNCHW);
  }
  static Shape nc(std::int64_t n, std::int64_t c) { return Shape({n, c}, Layout::kNC); }

  std::int64_t operator[](int i) const { return dims[static_cast<std::size_t>(i)]; }
  std::int64_t numel() const;
  bool same_dims(const Shape& other) const;
  std::string to_string() const;  // "[2,3,4]"
};

// Frees memory from aligned_alloc_floats.
struct AlignedFree {
  void operator()(float* p) const noexcept;
};
using AlignedFloats = std::unique_ptr<float[], AlignedFree>;
// `count` floats, 64-byte aligned, zero-filled. Throws std::bad_alloc.
AlignedFloats aligned_alloc_floats(std::size_t count);
// Same, not initialised (for arenas, whose users initialise what they take).
AlignedFloats aligned_alloc_floats_uninitialized(std::size_t count);

// An owning, contiguous float32 tensor. Copying is explicit (clone()); moving is cheap.
class Tensor {
 public:
  Tensor() = default;
  explicit Tensor(const Shape& shape);  // zero-filled
  Tensor(Tensor&&) noexcept = default;
  Tensor& operator=(Tensor&&) noexcept = default;
  Tensor(const Tensor&) = delete;
  Tensor& operator=(const Tensor&) = delete;

  Tensor clone() const;
  const Shape& shape() const { return shape_; }
  std::int64_t numel() const { return shape_.numel(); }
  float* data() { return data_.get(); }
  const float* data() const { return data_.get(); }
  float& operator[](std::int64_t i) { return data_[static_cast<std::size_t>(i)]; }
  float operator[](std::int64_t i) const { return data_[static_cast<std::size_t>(i)]; }
  void fill(float value);

 private:
  Shape shape_;
  AlignedFloats data_;
};

}  // namespace dvs::engine
