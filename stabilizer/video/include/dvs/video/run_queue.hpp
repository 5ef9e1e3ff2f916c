#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <utility>
#include <vector>

namespace dvs::video {

// A bounded blocking queue between two pipeline threads. push() waits while the queue is full,
// pop() while it is empty; close() wakes both: pushes are then dropped and pop() drains what is
// left, then returns nullopt. The bound is what keeps dvs_run's memory flat.
template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  // False when the queue was closed (the value is dropped).
  bool push(T value) {
    std::unique_lock lock(mutex_);
    not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) {
      return false;
    }
    items_.push_back(std::move(value));
    not_empty_.notify_one();
    return true;
  }

  std::optional<T> pop() {
    std::unique_lock lock(mutex_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (items_.empty()) {
      return std::nullopt;
    }
    T value = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return value;
  }

  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    not_full_.notify_all();
    not_empty_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable not_full_;
  std::condition_variable not_empty_;
  std::deque<T> items_;
  bool closed_ = false;
};

// Frame buffers handed back by the stage that is done with them, for the stage that fills the
// next frame: a 1080p 4:2:0 frame is 3 MB, and a fresh one per frame costs page faults (the
// allocator gives such blocks back to the system) on every first touch.
class FramePool {
 public:
  explicit FramePool(std::size_t capacity) : capacity_(capacity) {}

  // A buffer of an earlier frame, or an empty Mat; the caller create()s it to its size.
  cv::Mat take() {
    std::lock_guard lock(mutex_);
    if (free_.empty()) {
      return {};
    }
    cv::Mat m = std::move(free_.back());
    free_.pop_back();
    return m;
  }

  // Keeps `m` if nothing else refers to its data and the pool has room.
  void give(cv::Mat&& m) {
    if (!m.u || m.u->refcount != 1) {
      return;
    }
    std::lock_guard lock(mutex_);
    if (free_.size() < capacity_) {
      free_.push_back(std::move(m));
    }
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::vector<cv::Mat> free_;
};

}  // namespace dvs::video
