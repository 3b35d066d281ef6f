#include <gtest/gtest.h>

#include <cstdint>
#include <unordered_set>

#include "semap/base/cell_key.hpp"

namespace semap {
namespace {

TEST(CellKey, CellsInRangeGetDistinctKeysWithBit63Clear) {
  std::unordered_set<uint64_t> keys;
  const int64_t edges[] = {-(int64_t{1} << 20), -1, 0, 1, (int64_t{1} << 20) - 1};
  for (int64_t x : edges) {
    for (int64_t y : edges) {
      for (int64_t z : edges) {
        const uint64_t key = PackCell(x, y, z);
        EXPECT_EQ(key >> 63, 0u) << x << " " << y << " " << z;
        EXPECT_TRUE(keys.insert(key).second) << "cell " << x << " " << y << " " << z << " shares a key";
      }
    }
  }
  EXPECT_EQ(PackCell(Eigen::Vector3i(3, -4, 5)), PackCell(3, -4, 5));
  // x high, z low: neighbours on z differ in the low bits only.
  EXPECT_EQ(PackCell(7, 8, 10) - PackCell(7, 8, 9), 1u);
}

TEST(CellKey, MixBitsSpreadsNeighbouringCellsOverTheLowBits) {
  // The 4096 cells of a 16^3 cube, by the low 12 bits of their mixed key:
  // packed keys alone would put them in far fewer slots' neighbourhoods.
  std::unordered_set<uint64_t> slots;
  for (int x = 0; x < 16; ++x) {
    for (int y = 0; y < 16; ++y) {
      for (int z = 0; z < 16; ++z) slots.insert(MixBits(PackCell(x, y, z)) & 0xFFF);
    }
  }
  // A random function fills about 1 - 1/e of 4096 slots (2589).
  EXPECT_GT(slots.size(), 2400u);
  EXPECT_EQ(MixBits(0), 0u);
  EXPECT_NE(MixBits(1), MixBits(2));
}

}  // namespace
}  // namespace semap
