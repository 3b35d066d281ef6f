// Decodes the frames of a sequence on a background thread, a few frames
// ahead of the consumer, so that image decoding overlaps mapping on the
// second core. Frames come out in order; a decoding error is rethrown by
// Next() at the frame where it happened.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "semap/rgbd.hpp"

namespace semap {

class FramePrefetcher {
 public:
  /// Starts decoding `frames[indices[0]], frames[indices[1]], ...`.
  FramePrefetcher(const std::vector<FrameEntry>& frames, std::vector<size_t> indices,
                  const Intrinsics& intrinsics, size_t queue_size = 4);
  ~FramePrefetcher();
  FramePrefetcher(const FramePrefetcher&) = delete;
  FramePrefetcher& operator=(const FramePrefetcher&) = delete;

  /// The next frame in order, or nullopt after the last one. Throws what
  /// decoding threw.
  std::optional<RgbdImage> Next();

 private:
  void Run();

  const std::vector<FrameEntry>& frames_;
  std::vector<size_t> indices_;
  Intrinsics intrinsics_;
  size_t queue_size_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<RgbdImage> queue_;
  std::exception_ptr error_;
  bool done_ = false;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace semap
