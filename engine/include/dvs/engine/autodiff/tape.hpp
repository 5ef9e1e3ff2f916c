#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "dvs/engine/arena.hpp"
#include "dvs/engine/simd/level.hpp"
#include "dvs/engine/tensor.hpp"

namespace dvs::engine {

namespace ops {
struct KernelTable;  // engine/src/ops/kernel_table.hpp
}

// A trainable tensor with its gradient. `version` increases whenever `value` changes (optimizer
// step, loading), so layers that keep a derived form (packed weights) know to rebuild it.
struct Parameter {
  std::string name;
  Tensor value;
  std::uint64_t version = 0;

  Parameter() = default;
  Parameter(std::string n, const Shape& shape) : name(std::move(n)), value(shape), grad_(shape) {}

  // The gradient, for reading or accumulating (+=).
  Tensor& grad() {
    materialize_zero();
    return grad_;
  }
  const Tensor& grad() const {
    materialize_zero();
    return grad_;
  }
  // Zeroes the gradient without touching its memory (as PyTorch's grad = None): the next
  // grad() zeroes it, or a backward op that writes all of it (grad_for_overwrite) stores
  // instead of accumulating. The LSTM weight gradients are 14 MB at the design's size, so the
  // zeroing and the read half of += cost a memory pass each on every update.
  void zero_grad() { zero_pending_ = true; }
  // The gradient memory for an op that writes every element: *overwrite says whether it must
  // store (the gradient is zero, its memory stale) rather than accumulate.
  float* grad_for_overwrite(bool* overwrite) {
    *overwrite = zero_pending_;
    zero_pending_ = false;
    return grad_.data();
  }

 private:
  // Logically const: a pending zero is the gradient's value whether or not it is in memory.
  void materialize_zero() const {
    if (zero_pending_) {
      grad_.fill(0.0f);
      zero_pending_ = false;
    }
  }
  mutable Tensor grad_;
  mutable bool zero_pending_ = false;
};

// A value on the tape (an index; cheap to copy).
struct Var {
  int id = -1;
  bool valid() const { return id >= 0; }
};

class Tape;
struct TapeNode;
using BackwardFn = void (*)(Tape& tape, const TapeNode& node);

// One recorded op. The op's forward decides what it keeps: input/output values, parameters, a
// pointer to the layer (`op`) and arena memory of its own (`saved`, e.g. argmax indices).
struct TapeNode {
  BackwardFn backward = nullptr;
  int in[4] = {-1, -1, -1, -1};
  int out[2] = {-1, -1};
  Parameter* params[4] = {nullptr, nullptr, nullptr, nullptr};
  const void* op = nullptr;
  void* saved = nullptr;
  int iarg = 0;
};

// Which implementation the ops run: the SIMD kernels at `level`, or the plain references.
struct Backend {
  simd::Level level = simd::best_level();
  bool reference = false;
};

// Reverse-mode autodiff over a flat list of nodes: the forward pass appends a node per op, and
// backward() walks the list from the end, each node adding its inputs' and parameters' gradient
// contributions (+=). A whole unrolled sequence is one tape; there is no recursion anywhere, so
// the depth of the graph is limited by memory only. All values, gradients and saved data live in
// one Arena; clear() keeps that memory for the next sequence, so a repeated step of the same
// shapes allocates nothing once warm.
class Tape {
 public:
  explicit Tape(bool recording = true, Backend backend = {});

  bool recording() const { return recording_; }
  void set_recording(bool on) { recording_ = on; }
  const Backend& backend() const { return backend_; }
  void set_backend(const Backend& b);
  // The backend's op functions, looked up once here (at construction and set_backend), so
  // that no layer branches on the backend.
  const ops::KernelTable& kernels() const { return *kernels_; }

  // External memory, read-only, never copied and never differentiated.
  Var constant(const float* data, const Shape& shape);
  // Fresh arena memory (not initialised); requires_grad only matters while recording.
  Var make(const Shape& shape, bool requires_grad);
  Var make_zeroed(const Shape& shape, bool requires_grad);
  // The same data (and gradient) seen with another shape of the same size.
  Var reshape(Var v, const Shape& shape);
  // Rows [first, first + count) of v's first dimension: a view of the same data, whose gradient
  // is that part of v's gradient.
  Var rows(Var v, std::int64_t first, std::int64_t count);

  const float* data(Var v) const { return values_[idx(v)].data; }
  float* mutable_data(Var v);
  const Shape& shape(Var v) const { return values_[idx(v)].shape; }
  bool requires_grad(Var v) const { return values_[idx(v)].requires_grad; }
  // The gradient buffer of v (allocated zeroed on first use); v must require grad.
  float* grad(Var v);
  // The gradient if any contribution reached v, else null.
  const float* grad_or_null(Var v) const;

  // Memory an op keeps for its backward pass (argmax indices, gate activations): lives as long
  // as the tape's values.
  float* saved(std::size_t floats) { return arena_.alloc(floats); }
  template <class T>
  T* saved_as(std::size_t count) {
    return arena_.alloc_as<T>(count);
  }
  // Working memory of one op (padded copies, full-resolution gradients): valid until the next
  // op starts. Ops call begin_op() first; backward() does it before every node.
  float* temp(std::size_t floats) { return temp_.alloc(floats); }
  void begin_op() { temp_.reset(); }

  void record(const TapeNode& node);
  // Runs every recorded node in reverse order, then the deferred work. Seed the outputs'
  // gradients first via grad().
  void backward();
  // Work that an op batches over the whole tape, run once after every node of backward() (in the
  // order first deferred), e.g. an LSTM's weight gradient of all time steps as one product
  // instead of a rank-n update per step. `key` names the work (the layer); deferring a key
  // again before the end of backward() does nothing.
  using DeferredFn = void (*)(Tape& tape, const void* key);
  void defer(DeferredFn fn, const void* key);
  // The recorded nodes, in forward order (for deferred work that gathers its nodes' data).
  const std::vector<TapeNode>& nodes() const { return nodes_; }
  // Forgets all values and nodes; keeps the memory.
  void clear();

  std::size_t node_count() const { return nodes_.size(); }
  std::size_t value_count() const { return values_.size(); }
  // Values, gradients and saved data (the tape proper).
  std::size_t arena_bytes_in_use() const { return arena_.used_floats() * sizeof(float); }
  std::size_t arena_bytes_peak() const { return arena_.peak_floats() * sizeof(float); }
  // The largest working memory any single op needed.
  std::size_t temp_bytes_peak() const { return temp_.peak_floats() * sizeof(float); }

 private:
  struct Value {
    float* data = nullptr;
    float* grad = nullptr;
    Shape shape;
    bool requires_grad = false;
    bool external = false;
    int alias_of = -1;
    std::size_t offset = 0;  // of a view's data and gradient in its root's, in floats
  };
  std::size_t idx(Var v) const;
  int root(int id) const;

  std::vector<Value> values_;
  std::vector<TapeNode> nodes_;
  std::vector<std::pair<DeferredFn, const void*>> deferred_;
  Arena arena_;
  Arena temp_;
  Backend backend_;
  const ops::KernelTable* kernels_;
  bool recording_;
};

}  // namespace dvs::engine
