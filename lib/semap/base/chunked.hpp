// An array that grows in fixed chunks of 2^kChunkBits elements: elements never
// move, growth never copies (a std::vector's doubling copy dominated voxel
// integration), and the unused capacity is below one chunk (a doubling vector
// holds up to twice its size).
#pragma once

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

namespace semap {

/// madvise(MADV_HUGEPAGE) where available; no effect otherwise.
void AdviseHugePages(void* p, size_t bytes);

/// kHugePages: chunks are 2 MB aligned and advised as transparent huge pages
/// (first-touch page faults were a fifth of integration time); choose the
/// chunk so its bytes are close to a multiple of 2 MB.
template <typename T, int kChunkBits, bool kHugePages = false>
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
      if ((size_ & kMask) == 0 && (size_ >> kChunkBits) == chunks_.size()) chunks_.emplace_back(AllocateChunk());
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
    return chunks_.size() * ChunkBytes() + chunks_.capacity() * sizeof(chunks_[0]);
  }

 private:
  static_assert(std::is_trivially_destructible_v<T>, "chunks are freed without destructors");
  static constexpr size_t kMask = (size_t{1} << kChunkBits) - 1;
  static constexpr size_t kHuge = size_t{2} << 20;
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  static constexpr size_t ChunkBytes() {
    const size_t bytes = (kMask + 1) * sizeof(T);
    return kHugePages ? (bytes + kHuge - 1) / kHuge * kHuge : bytes;
  }
  static T* AllocateChunk() {
    void* p = kHugePages ? std::aligned_alloc(kHuge, ChunkBytes()) : std::malloc(ChunkBytes());
    if (!p) throw std::bad_alloc();
    if (kHugePages) AdviseHugePages(p, ChunkBytes());
    return static_cast<T*>(p);
  }

  std::vector<std::unique_ptr<T[], Free>> chunks_;
  size_t size_ = 0;
};

}  // namespace semap
