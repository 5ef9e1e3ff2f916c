#include "dvs/engine/autodiff/tape.hpp"

#include <cstring>
#include <stdexcept>

#include "../ops/kernel_table.hpp"

namespace dvs::engine {

Tape::Tape(bool recording, Backend backend)
    : backend_(backend),
      kernels_(&ops::kernel_table(backend.level, backend.reference)),
      recording_(recording) {}

void Tape::set_backend(const Backend& b) {
  backend_ = b;
  kernels_ = &ops::kernel_table(b.level, b.reference);
}

std::size_t Tape::idx(Var v) const {
  if (v.id < 0 || static_cast<std::size_t>(v.id) >= values_.size()) {
    throw std::out_of_range("Tape: Var " + std::to_string(v.id) + " is not on this tape");
  }
  return static_cast<std::size_t>(v.id);
}

int Tape::root(int id) const {
  while (values_[static_cast<std::size_t>(id)].alias_of >= 0) {
    id = values_[static_cast<std::size_t>(id)].alias_of;
  }
  return id;
}

Var Tape::constant(const float* data, const Shape& shape) {
  Value v;
  v.data = const_cast<float*>(data);  // never written: mutable_data refuses external values
  v.shape = shape;
  v.external = true;
  values_.push_back(v);
  return Var{static_cast<int>(values_.size() - 1)};
}

Var Tape::make(const Shape& shape, bool requires_grad) {
  Value v;
  v.data = arena_.alloc(static_cast<std::size_t>(shape.numel()));
  v.shape = shape;
  v.requires_grad = requires_grad && recording_;
  values_.push_back(v);
  return Var{static_cast<int>(values_.size() - 1)};
}

Var Tape::make_zeroed(const Shape& shape, bool requires_grad) {
  Var v = make(shape, requires_grad);
  std::memset(values_[idx(v)].data, 0, static_cast<std::size_t>(shape.numel()) * sizeof(float));
  return v;
}

Var Tape::reshape(Var v, const Shape& shape) {
  const Value src = values_[idx(v)];
  if (src.shape.numel() != shape.numel()) {
    throw std::invalid_argument("Tape::reshape: " + src.shape.to_string() + " to " +
                                shape.to_string() + " changes the size");
  }
  Value a = src;
  a.shape = shape;
  a.alias_of = v.id;
  a.grad = nullptr;
  values_.push_back(a);
  return Var{static_cast<int>(values_.size() - 1)};
}

Var Tape::rows(Var v, std::int64_t first, std::int64_t count) {
  const Value src = values_[idx(v)];
  if (src.shape.rank < 1 || first < 0 || count < 1 || first + count > src.shape[0]) {
    throw std::invalid_argument("Tape::rows: rows [" + std::to_string(first) + ", " +
                                std::to_string(first + count) + ") of " + src.shape.to_string());
  }
  Value a = src;
  a.shape.dims[0] = count;
  const std::size_t row = static_cast<std::size_t>(src.shape.numel() / src.shape[0]);
  a.data = src.data + static_cast<std::size_t>(first) * row;
  a.offset = src.offset + static_cast<std::size_t>(first) * row;
  a.alias_of = v.id;
  a.grad = nullptr;
  values_.push_back(a);
  return Var{static_cast<int>(values_.size() - 1)};
}

float* Tape::mutable_data(Var v) {
  Value& val = values_[idx(v)];
  if (val.external) {
    throw std::logic_error("Tape: a constant's memory belongs to the caller");
  }
  return val.data;
}

float* Tape::grad(Var v) {
  const std::size_t offset = values_[idx(v)].offset;
  Value& val = values_[static_cast<std::size_t>(root(v.id))];
  if (!val.requires_grad) {
    throw std::logic_error("Tape::grad: value does not require grad");
  }
  if (val.grad == nullptr) {
    val.grad = arena_.alloc_zeroed(static_cast<std::size_t>(val.shape.numel()));
  }
  return val.grad + offset;
}

const float* Tape::grad_or_null(Var v) const {
  const std::size_t offset = values_[idx(v)].offset;
  const float* g = values_[static_cast<std::size_t>(root(v.id))].grad;
  return g ? g + offset : nullptr;
}

void Tape::record(const TapeNode& node) {
  if (recording_) {
    nodes_.push_back(node);
  }
}

void Tape::backward() {
  for (std::size_t i = nodes_.size(); i-- > 0;) {
    const TapeNode& node = nodes_[i];
    // A node whose outputs received no gradient contributes nothing.
    bool any = false;
    for (int o : node.out) {
      if (o >= 0 && grad_or_null(Var{o}) != nullptr) {
        any = true;
      }
    }
    if (any) {
      begin_op();
      node.backward(*this, node);
    }
  }
  // Deferred work may defer nothing new; the list is walked by index all the same.
  for (std::size_t i = 0; i < deferred_.size(); ++i) {
    begin_op();
    deferred_[i].first(*this, deferred_[i].second);
  }
  deferred_.clear();
}

void Tape::defer(DeferredFn fn, const void* key) {
  for (const auto& d : deferred_) {
    if (d.first == fn && d.second == key) {
      return;
    }
  }
  deferred_.emplace_back(fn, key);
}

void Tape::clear() {
  values_.clear();
  nodes_.clear();
  deferred_.clear();
  arena_.reset();
  temp_.reset();
}

}  // namespace dvs::engine
