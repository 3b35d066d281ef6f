// Integer cells (voxels, blocks, grid cells) packed in one 64-bit key, and
// the hash that spreads such keys over an open-addressing table.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace semap {

constexpr int kCellKeyBits = 21;  ///< per axis: x high, z low
constexpr int64_t kCellKeyOffset = int64_t{1} << (kCellKeyBits - 1);
constexpr uint64_t kCellKeyMask = (uint64_t{1} << kCellKeyBits) - 1;

/// Cells within +-2^20 on each axis packed in one word, 21 bits per axis; a
/// cell outside that range wraps (for a hash key that only makes a
/// collision). Bit 63 stays clear, so ~0 is free to mark an empty slot.
inline uint64_t PackCell(int64_t x, int64_t y, int64_t z) {
  return ((static_cast<uint64_t>(x + kCellKeyOffset) & kCellKeyMask) << (2 * kCellKeyBits)) |
         ((static_cast<uint64_t>(y + kCellKeyOffset) & kCellKeyMask) << kCellKeyBits) |
         (static_cast<uint64_t>(z + kCellKeyOffset) & kCellKeyMask);
}
inline uint64_t PackCell(const Eigen::Vector3i& c) { return PackCell(c.x(), c.y(), c.z()); }

/// splitmix64's finalizer: every bit of `key` reaches the low bits that pick
/// a slot.
inline uint64_t MixBits(uint64_t key) {
  key ^= key >> 30;
  key *= 0xbf58476d1ce4e5b9ULL;
  key ^= key >> 27;
  key *= 0x94d049bb133111ebULL;
  return key ^ (key >> 31);
}

}  // namespace semap
