// Buffers handed back by the consumer of a pipeline stage for the stage to
// fill again, so that a stage producing large items (a frame's cloud) reuses
// their memory instead of allocating and faulting in new pages per item.
#pragma once

#include <cstddef>
#include <mutex>
#include <utility>
#include <vector>

namespace semap {

template <typename T>
class BufferPool {
 public:
  /// Holds at most `capacity` buffers; more given back are freed.
  /// Room for all of them is reserved: the pool never reallocates, so
  /// buffers whose move may throw (a WorldCloud, through Eigen's
  /// AlignedBox) are never copied.
  explicit BufferPool(size_t capacity) : capacity_(capacity) { free_.reserve(capacity); }

  /// A buffer given back earlier (its contents are stale), or a new one.
  T Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return T{};
    T buffer = std::move(free_.back());
    free_.pop_back();
    return buffer;
  }

  void Give(T buffer) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.size() < capacity_) free_.push_back(std::move(buffer));
  }

 private:
  size_t capacity_;
  std::mutex mutex_;
  std::vector<T> free_;
};

}  // namespace semap
