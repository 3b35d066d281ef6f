#include <gtest/gtest.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "semap/base/chunked.hpp"

namespace semap {
namespace {

// Chunks of 2^10 elements; touched ahead, each is 2 MB aligned, and the next
// one is allocated and touched on a helper thread.
template <bool kAhead>
void AppendAcrossChunks() {
  Chunked<uint32_t, 10, kAhead> array;
  std::vector<const uint32_t*> where;
  for (uint32_t i = 0; i < 5000; ++i) {
    array.push_back(i * 3);
    where.push_back(&array[i]);
  }
  ASSERT_EQ(array.size(), 5000u);
  EXPECT_EQ(array.capacity(), 5u * 1024);
  for (uint32_t i = 0; i < 5000; ++i) {
    ASSERT_EQ(array[i], i * 3);
    ASSERT_EQ(&array[i], where[i]) << "element " << i << " moved";
  }
  // The chunk touched ahead counts in the memory, not in the capacity.
  const size_t chunk_bytes = kAhead ? size_t{2} << 20 : 1024 * sizeof(uint32_t);
  EXPECT_GE(array.MemoryBytes(), (kAhead ? 6 : 5) * chunk_bytes);
  EXPECT_LT(array.MemoryBytes(), (kAhead ? 7 : 6) * chunk_bytes);
  // Moved, the elements stay where they were; the source is empty.
  Chunked<uint32_t, 10, kAhead> moved = std::move(array);
  EXPECT_EQ(moved.size(), 5000u);
  EXPECT_EQ(&moved[4321], where[4321]);
  EXPECT_EQ(moved[4321], 4321u * 3);
  moved.Append(2000, 7);  // two more chunks, the first from the helper
  EXPECT_EQ(moved[6999], 7u);
  EXPECT_EQ(moved[4999], 4999u * 3);
}

TEST(Chunked, ElementsNeverMoveAcrossChunks) { AppendAcrossChunks<false>(); }

TEST(Chunked, ChunksTouchedAheadComeFromTheHelperAndNeverMove) { AppendAcrossChunks<true>(); }

TEST(Chunked, DestroyedWhileTheHelperTouchesTheNextChunk) {
  // The helper may still be touching when the array goes: it is waited for
  // and its chunk freed (the sanitizer build checks for leaks).
  for (int round = 0; round < 20; ++round) {
    Chunked<uint64_t, 8, true> array;
    array.Append(257, 1);
    // Two chunks, the one ahead, and the table of two chunk pointers.
    EXPECT_EQ(array.MemoryBytes(), 3 * (size_t{2} << 20) + 2 * sizeof(void*));
  }
}

}  // namespace
}  // namespace semap
