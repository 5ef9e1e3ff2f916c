#pragma once

#include <exception>
#include <thread>
#include <utility>

namespace dvs::video::pipeline {

// Runs `body` on a thread and keeps its exception for the caller.
class Worker {
 public:
  template <typename F>
  explicit Worker(F body) {
    thread_ = std::thread([this, body = std::move(body)]() mutable {
      try {
        body();
      } catch (...) {
        error_ = std::current_exception();
      }
    });
  }
  ~Worker() {
    if (thread_.joinable())
      thread_.join();
  }
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;
  void join() {
    if (thread_.joinable())
      thread_.join();
    if (error_)
      std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  std::thread thread_;
  std::exception_ptr error_;
};

}  // namespace dvs::video::pipeline
