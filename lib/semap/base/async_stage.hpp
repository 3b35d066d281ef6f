// A pipeline stage on its own thread: it calls `produce` repeatedly, a few
// results ahead of the consumer, until `produce` returns nullopt. Results come
// out of Next() in order; an exception thrown by `produce` is rethrown by
// Next() at the position where it happened. Stages chain: one stage's produce
// may call the previous stage's Next(). semap map runs decoding and ICP
// registration this way, each overlapping the integration of earlier frames.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

namespace semap {

template <typename T>
class AsyncStage {
 public:
  AsyncStage(std::function<std::optional<T>()> produce, size_t queue_size = 4)
      : produce_(std::move(produce)), queue_size_(queue_size < 1 ? 1 : queue_size), thread_([this] { Run(); }) {}

  ~AsyncStage() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  AsyncStage(const AsyncStage&) = delete;
  AsyncStage& operator=(const AsyncStage&) = delete;

  /// The next result in order, or nullopt after the last one.
  std::optional<T> Next() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return !queue_.empty() || done_; });
    if (!queue_.empty()) {
      T value = std::move(queue_.front());
      queue_.pop_front();
      cv_.notify_all();
      return value;
    }
    if (error_) std::rethrow_exception(error_);
    return std::nullopt;
  }

 private:
  void Run() {
    for (;;) {
      std::optional<T> value;
      std::exception_ptr error;
      try {
        value = produce_();
      } catch (...) {
        error = std::current_exception();
      }
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || queue_.size() < queue_size_; });
      if (stop_) break;
      if (error) error_ = error;
      if (error || !value) break;
      queue_.push_back(std::move(*value));
      cv_.notify_all();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    cv_.notify_all();
  }

  std::function<std::optional<T>()> produce_;
  size_t queue_size_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<T> queue_;
  std::exception_ptr error_;
  bool done_ = false;
  bool stop_ = false;
  std::thread thread_;  // last: starts after the other members exist
};

}  // namespace semap
