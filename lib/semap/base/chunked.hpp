// An array that grows in fixed chunks of 2^kChunkBits elements: elements never
// move, growth never copies (a std::vector's doubling copy dominated voxel
// integration), and the unused capacity is below one chunk (a doubling vector
// holds up to twice its size).
#pragma once

#include <cstddef>
#include <cstdlib>
#include <future>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

namespace semap {

/// kTouchAhead: the next chunk is allocated and its pages touched on a
/// helper thread while the current one fills, so the kernel's zeroing of
/// fresh pages (half of voxel integration on a virtual machine that backs
/// its memory lazily) is not paid by the thread that appends. Chunks are
/// 2 MB aligned (choose the chunk so its bytes are close to a multiple of
/// 2 MB) but not advised as transparent huge pages: on this project's
/// virtual machine, whose guest hands freed memory back to the host, a huge
/// page touched after that costs 3.0-3.6 ms a MB against 0.4-0.6 for small
/// pages, and the whole posts command took 1.63 s against 1.95 with huge
/// pages (medians of 5, each run after a pause); the system's THP policy
/// still decides.
template <typename T, int kChunkBits, bool kTouchAhead = false>
class Chunked {
 public:
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T& operator[](size_t i) { return chunks_[i >> kChunkBits][i & kMask]; }
  const T& operator[](size_t i) const { return chunks_[i >> kChunkBits][i & kMask]; }
  T& back() { return (*this)[size_ - 1]; }

  /// Appends `n` copies of `value`; returns the index of the first.
  size_t Append(size_t n, const T& value) {
    const size_t first = size_;
    for (size_t k = 0; k < n; ++k) {
      if ((size_ & kMask) == 0 && (size_ >> kChunkBits) == chunks_.size()) chunks_.push_back(NextChunk());
      new (&(*this)[size_]) T(value);
      ++size_;
    }
    return first;
  }
  void push_back(const T& value) { Append(1, value); }
  /// Drops the last element; a chunk emptied this way is freed only when a
  /// second one is empty too, so alternating push/pop does not thrash.
  void pop_back() {
    --size_;
    if (chunks_.size() > (size_ >> kChunkBits) + 2) chunks_.pop_back();
  }

  /// Elements the allocated chunks hold.
  size_t capacity() const { return chunks_.size() * (kMask + 1); }
  /// Bytes of the chunks and of the chunk table.
  size_t MemoryBytes() const {
    return (chunks_.size() + (ahead_.valid() ? 1 : 0)) * ChunkBytes() + chunks_.capacity() * sizeof(chunks_[0]);
  }

 private:
  static_assert(std::is_trivially_destructible_v<T>, "chunks are freed without destructors");
  static constexpr size_t kMask = (size_t{1} << kChunkBits) - 1;
  static constexpr size_t kAlign = size_t{2} << 20;
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  static constexpr size_t ChunkBytes() {
    const size_t bytes = (kMask + 1) * sizeof(T);
    return kTouchAhead ? (bytes + kAlign - 1) / kAlign * kAlign : bytes;
  }
  using ChunkPtr = std::unique_ptr<T[], Free>;
  static ChunkPtr AllocateChunk() {
    void* p = kTouchAhead ? std::aligned_alloc(kAlign, ChunkBytes()) : std::malloc(ChunkBytes());
    if (!p) throw std::bad_alloc();
    return ChunkPtr(static_cast<T*>(p));
  }
  /// A chunk whose pages are all mapped: one byte written per 4 KB page.
  static ChunkPtr AllocateTouchedChunk() {
    ChunkPtr chunk = AllocateChunk();
    volatile char* bytes = reinterpret_cast<char*>(chunk.get());
    for (size_t b = 0; b < ChunkBytes(); b += 4096) bytes[b] = 0;
    return chunk;
  }
  /// The chunk to append into next; with kTouchAhead the one touched ahead
  /// (an allocation failure there is rethrown here), and the one after it is
  /// started.
  ChunkPtr NextChunk() {
    if (!kTouchAhead) return AllocateChunk();
    ChunkPtr chunk = ahead_.valid() ? ahead_.get() : AllocateChunk();
    ahead_ = std::async(std::launch::async, &AllocateTouchedChunk);
    return chunk;
  }

  std::vector<ChunkPtr> chunks_;
  /// kTouchAhead: the next chunk, being touched (its future's destructor waits
  /// for the helper and frees the chunk).
  std::future<ChunkPtr> ahead_;
  size_t size_ = 0;
};

}  // namespace semap
