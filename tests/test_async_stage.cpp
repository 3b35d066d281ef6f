#include <gtest/gtest.h>

#include <stdexcept>

#include "semap/base/async_stage.hpp"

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

}  // namespace
}  // namespace semap
