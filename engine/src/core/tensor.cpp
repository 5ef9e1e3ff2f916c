#include "dvs/engine/tensor.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>

namespace dvs::engine {

Shape::Shape(std::initializer_list<std::int64_t> d, Layout l) : layout(l) {
  if (d.size() > 4) {
    throw std::invalid_argument("Shape: at most 4 dimensions, got " + std::to_string(d.size()));
  }
  rank = static_cast<int>(d.size());
  std::size_t i = 0;
  for (std::int64_t v : d) {
    if (v < 0) {
      throw std::invalid_argument("Shape: negative dimension " + std::to_string(v));
    }
    dims[i++] = v;
  }
  if ((l == Layout::kNCHW && rank != 4) || (l == Layout::kNC && rank != 2)) {
    throw std::invalid_argument("Shape: layout does not match rank " + std::to_string(rank));
  }
}

std::int64_t Shape::numel() const {
  std::int64_t n = 1;
  for (int i = 0; i < rank; ++i) {
    n *= dims[static_cast<std::size_t>(i)];
  }
  return n;
}

bool Shape::same_dims(const Shape& other) const {
  if (rank != other.rank) {
    return false;
  }
  for (int i = 0; i < rank; ++i) {
    if ((*this)[i] != other[i]) {
      return false;
    }
  }
  return true;
}

std::string Shape::to_string() const {
  std::string s = "[";
  for (int i = 0; i < rank; ++i) {
    if (i > 0) {
      s += ',';
    }
    s += std::to_string((*this)[i]);
  }
  return s + "]";
}

void AlignedFree::operator()(float* p) const noexcept {
  std::free(p);
}

AlignedFloats aligned_alloc_floats_uninitialized(std::size_t count) {
  if (count == 0) {
    return AlignedFloats();
  }
  const std::size_t bytes =
      (count * sizeof(float) + kTensorAlignment - 1) / kTensorAlignment * kTensorAlignment;
  void* p = std::aligned_alloc(kTensorAlignment, bytes);
  if (p == nullptr) {
    throw std::bad_alloc();
  }
  return AlignedFloats(static_cast<float*>(p));
}

AlignedFloats aligned_alloc_floats(std::size_t count) {
  AlignedFloats p = aligned_alloc_floats_uninitialized(count);
  if (count > 0) {
    std::memset(p.get(), 0, count * sizeof(float));
  }
  return p;
}

Tensor::Tensor(const Shape& shape)
    : shape_(shape), data_(aligned_alloc_floats(static_cast<std::size_t>(shape.numel()))) {}

Tensor Tensor::clone() const {
  Tensor t(shape_);
  if (numel() > 0) {
    std::memcpy(t.data(), data(), static_cast<std::size_t>(numel()) * sizeof(float));
  }
  return t;
}

void Tensor::fill(float value) {
  std::fill(data(), data() + numel(), value);
}

}  // namespace dvs::engine
