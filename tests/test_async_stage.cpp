#include <gtest/gtest.h>

#include <stdexcept>

#include "semap/base/async_stage.hpp"
#include "semap/base/buffer_pool.hpp"

namespace semap {
namespace {

TEST(AsyncStage, KeepsOrderThroughChainedStages) {
  AsyncStage<int> numbers([n = 0]() mutable -> std::optional<int> {
    if (n == 100) return std::nullopt;
    return n++;
  }, 3);
  AsyncStage<int> squares([&]() -> std::optional<int> {
    const std::optional<int> v = numbers.Next();
    if (!v) return std::nullopt;
    return *v * *v;
  });
  for (int i = 0; i < 100; ++i) {
    const std::optional<int> v = squares.Next();
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(*v, i * i);
  }
  EXPECT_FALSE(squares.Next().has_value());
  EXPECT_FALSE(squares.Next().has_value());
}

TEST(AsyncStage, RethrowsAtThePositionOfTheError) {
  AsyncStage<int> stage([n = 0]() mutable -> std::optional<int> {
    if (n == 3) throw std::runtime_error("frame 3 is corrupt");
    return n++;
  });
  for (int i = 0; i < 3; ++i) EXPECT_EQ(stage.Next(), i);
  EXPECT_THROW(stage.Next(), std::runtime_error);
}

TEST(AsyncStage, StopsCleanlyWhenDestroyedEarly) {
  int produced = 0;
  {
    AsyncStage<int> endless([&]() -> std::optional<int> { return produced++; }, 2);
    EXPECT_EQ(endless.Next(), 0);
  }  // must join without consuming the rest
  EXPECT_LE(produced, 5);
}

TEST(BufferPool, HandsBackTheMemoryOfBuffersGivenAndHoldsNoMoreThanItsCapacity) {
  BufferPool<std::vector<int>> pool(2);
  EXPECT_TRUE(pool.Take().empty());  // nothing given yet: a new buffer
  std::vector<int> a(1000), b(2000), c(3000);
  const int* a_data = a.data();
  pool.Give(std::move(a));
  pool.Give(std::move(b));
  pool.Give(std::move(c));  // beyond the capacity: freed
  std::vector<int> first = pool.Take(), second = pool.Take();
  EXPECT_EQ(first.size() + second.size(), 3000u);
  EXPECT_TRUE(first.data() == a_data || second.data() == a_data);
  EXPECT_TRUE(pool.Take().empty());
}

TEST(BufferPool, StagesPassBuffersBackAndForth) {
  // A producer stage filling buffers the consumer gives back: every item
  // arrives intact and at most queue + 2 buffers ever exist.
  BufferPool<std::vector<int>> pool(4);
  int made = 0;
  AsyncStage<std::vector<int>> fill([&, n = 0]() mutable -> std::optional<std::vector<int>> {
    if (n == 200) return std::nullopt;
    std::vector<int> buffer = pool.Take();
    if (buffer.capacity() == 0) ++made;
    buffer.assign(100, n++);
    return buffer;
  }, 2);
  for (int i = 0; i < 200; ++i) {
    std::optional<std::vector<int>> buffer = fill.Next();
    ASSERT_TRUE(buffer.has_value());
    EXPECT_EQ(buffer->front(), i);
    EXPECT_EQ(buffer->back(), i);
    pool.Give(std::move(*buffer));
  }
  EXPECT_FALSE(fill.Next().has_value());
  EXPECT_LE(made, 4);
}

}  // namespace
}  // namespace semap
