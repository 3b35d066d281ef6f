// Post positions on a lattice of 2^-11 m (about 0.5 mm) within +-512 m of
// the world origin, 21 bits per axis in one 64-bit word: exact, compact and
// the same for every post merged at the same place. Positions in metres in
// frame W.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "semap/base/cell_key.hpp"

namespace semap {

/// Posts are kept on a lattice of 2^-11 m within +-512 m of the world
/// origin; a post outside that range is an Error.
constexpr double kPostLatticeM = 1.0 / 2048.0;
constexpr double kPostRangeM = 512.0;
constexpr int kPostLatticeBits = 21;  ///< per axis: x high, z low
constexpr int64_t kPostLatticeOffset = int64_t{1} << (kPostLatticeBits - 1);
constexpr uint64_t kPostLatticeMask = (uint64_t{1} << kPostLatticeBits) - 1;

/// Lattice coordinates (or merge cells) packed in one word, 21 bits per axis;
/// coordinates outside +-2^20 wrap (for cells that only makes hash collisions).
inline uint64_t PackPostLattice(int64_t x, int64_t y, int64_t z) { return PackCell(x, y, z); }
/// Lattice coordinates of `p_W`; throws Error when p_W is outside +-kPostRangeM.
uint64_t PackPostPosition(const Eigen::Vector3f& p_W);
/// Lattice coordinate of axis 0 (x), 1 or 2 of packed coordinates.
inline int64_t PostLatticeAxis(uint64_t position_q, int axis) {
  return static_cast<int64_t>((position_q >> ((2 - axis) * kPostLatticeBits)) & kPostLatticeMask) - kPostLatticeOffset;
}
inline Eigen::Vector3f UnpackPostPosition(uint64_t position_q) {
  return Eigen::Vector3f(static_cast<float>(PostLatticeAxis(position_q, 0) * kPostLatticeM),
                         static_cast<float>(PostLatticeAxis(position_q, 1) * kPostLatticeM),
                         static_cast<float>(PostLatticeAxis(position_q, 2) * kPostLatticeM));
}
/// The running mean of `count` merged positions at `mean_q` and one more at
/// `q`, rounded to the lattice per axis (halves away from 0).
uint64_t MergedPosition(uint64_t mean_q, int count, uint64_t q);

}  // namespace semap
