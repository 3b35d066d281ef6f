#include "semap/prefetch.hpp"

namespace semap {

FramePrefetcher::FramePrefetcher(const std::vector<FrameEntry>& frames, std::vector<size_t> indices,
                                 const Intrinsics& intrinsics, size_t queue_size)
    : frames_(frames),
      indices_(std::move(indices)),
      intrinsics_(intrinsics),
      queue_size_(std::max<size_t>(1, queue_size)),
      thread_(&FramePrefetcher::Run, this) {}

FramePrefetcher::~FramePrefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void FramePrefetcher::Run() {
  for (size_t i : indices_) {
    RgbdImage image;
    std::exception_ptr error;
    try {
      image = LoadRgbd(frames_[i], intrinsics_);
    } catch (...) {
      error = std::current_exception();
    }
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return stop_ || queue_.size() < queue_size_; });
    if (stop_) return;
    if (error) {
      error_ = error;
      break;
    }
    queue_.push_back(std::move(image));
    cv_.notify_all();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  done_ = true;
  cv_.notify_all();
}

std::optional<RgbdImage> FramePrefetcher::Next() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [&] { return !queue_.empty() || done_; });
  if (!queue_.empty()) {
    RgbdImage image = std::move(queue_.front());
    queue_.pop_front();
    cv_.notify_all();
    return image;
  }
  if (error_) std::rethrow_exception(error_);
  return std::nullopt;
}

}  // namespace semap
