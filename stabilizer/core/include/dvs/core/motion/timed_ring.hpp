#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

// What a bounded queue does when a push finds it full.
enum class OverflowPolicy : std::uint8_t {
  kDropOldest,  // forget the oldest element and count it in dropped()
  kThrow,       // refuse the push with std::length_error; the queue is unchanged
};

// A fixed-capacity ring of time-stamped elements (anything with a `t_ns` member) in strictly
// increasing time. Storage is allocated once in the constructor; push, evict and lookups never
// allocate. Index 0 is the oldest element.
template <typename T>
class TimedRing {
 public:
  explicit TimedRing(std::size_t capacity, OverflowPolicy policy = OverflowPolicy::kDropOldest)
      : buf_(capacity), policy_(policy) {
    if (capacity < 2) {
      throw std::invalid_argument("TimedRing: capacity must be at least 2, got " +
                                  std::to_string(capacity));
    }
  }

  // Appends `value`; its t_ns must be greater than the newest element's (std::invalid_argument).
  void push(const T& value) {
    if (size_ > 0 && value.t_ns <= back().t_ns) {
      throw std::invalid_argument("TimedRing: time " + std::to_string(value.t_ns) +
                                  " ns does not increase past " + std::to_string(back().t_ns) +
                                  " ns");
    }
    if (size_ == buf_.size()) {
      if (policy_ == OverflowPolicy::kThrow) {
        throw std::length_error("TimedRing: full at capacity " + std::to_string(buf_.size()) +
                                "; evict_before() what is no longer needed");
      }
      pop_front();
      ++dropped_;
    }
    buf_[(head_ + size_) % buf_.size()] = value;
    ++size_;
  }

  // Drops elements that no lookup at or after time t can need: everything older than the newest
  // element with t_ns <= t (that one stays, so interpolation at t still works).
  void evict_before(TimeNs t) {
    while (size_ >= 2 && (*this)[1].t_ns <= t) {
      pop_front();
    }
  }

  void clear() {
    head_ = 0;
    size_ = 0;
  }

  const T& operator[](std::size_t i) const { return buf_[(head_ + i) % buf_.size()]; }
  const T& front() const { return (*this)[0]; }
  const T& back() const { return (*this)[size_ - 1]; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::size_t capacity() const { return buf_.size(); }
  // Elements forgotten by kDropOldest since construction.
  std::uint64_t dropped() const { return dropped_; }

  // Index of the last element with t_ns <= t, or -1 when t precedes them all (binary search).
  std::ptrdiff_t floor_index(TimeNs t) const {
    std::ptrdiff_t lo = -1;
    auto hi = static_cast<std::ptrdiff_t>(size_);
    while (hi - lo > 1) {
      const std::ptrdiff_t mid = lo + (hi - lo) / 2;
      if ((*this)[static_cast<std::size_t>(mid)].t_ns <= t) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    return lo;
  }

 private:
  void pop_front() {
    head_ = (head_ + 1) % buf_.size();
    --size_;
  }

  std::vector<T> buf_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  OverflowPolicy policy_;
  std::uint64_t dropped_ = 0;
};

}  // namespace dvs::core
