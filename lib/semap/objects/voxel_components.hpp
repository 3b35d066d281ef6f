// Connected components over a subset of a VoxelMap's voxels, on a coarse grid
// of cells of `cell_voxels`^3 voxels: two selected voxels are connected when
// their cells are equal or 26-neighbours, so gaps of up to one cell (holes in
// a depth-sensed surface) do not split a surface, and parts more than two
// cells apart never join. Exact, linear in the selected voxels, and
// deterministic: components are numbered in the order of their first voxel.
// The cells of a whole map and their neighbours can be found once
// (VoxelCells), so that the components of many of its subsets (each dominant
// plane's voxels, the segments off the planes) need no hashing.
#pragma once

#include <cstdint>
#include <vector>

#include "semap/mapping/voxel_map.hpp"

namespace semap {

struct VoxelComponents {
  std::vector<int32_t> component_of;  ///< per map voxel, -1 = not selected
  std::vector<uint32_t> sizes;        ///< voxels per component
  size_t count() const { return sizes.size(); }
};

/// A map's voxels in cells of cell_voxels^3 voxels, with each cell's
/// occupied neighbours. The cells' numbers follow the box of cells (or their
/// first voxels, when the box is too sparse for a bitmap); no component
/// depends on them.
struct VoxelCells {
  int cell_voxels = 1;
  std::vector<uint32_t> cell_of;      ///< per map voxel: its cell
  Eigen::Matrix3Xi cells;             ///< per cell: its coordinates (voxel key / cell_voxels, floored)
  std::vector<uint32_t> voxel_begin;  ///< cell c holds voxels[voxel_begin[c] .. voxel_begin[c + 1])
  std::vector<uint32_t> voxels;       ///< each cell's voxels, increasing
  /// Cell c's occupied neighbours among the 13 of the half dx*9 + dy*3 + dz > 0
  /// (the other 13 have c among theirs): neighbours[neighbour_begin[c] .. neighbour_begin[c + 1]).
  std::vector<uint32_t> neighbour_begin, neighbours;
  size_t count() const { return voxel_begin.empty() ? 0 : voxel_begin.size() - 1; }
};

/// The cells of every voxel of `map`. cell_voxels >= 1 (throws Error otherwise).
VoxelCells FindVoxelCells(const VoxelMap& map, int cell_voxels);

/// Components of the voxels i of `map` with selected[i] != 0 (selected has
/// map.size() entries; throws Error otherwise). cell_voxels >= 1.
VoxelComponents ConnectedComponents(const VoxelMap& map, const std::vector<uint8_t>& selected, int cell_voxels);

/// The same for a list of voxel indices (increasing): the component of
/// voxels[k] is component_of[k] (component_of has voxels.size() entries).
VoxelComponents ConnectedComponents(const VoxelMap& map, const std::vector<uint32_t>& voxels, int cell_voxels);

/// The same two on the cells of the whole map: the same components as with
/// the map and cells.cell_voxels.
VoxelComponents ConnectedComponents(const VoxelCells& cells, const std::vector<uint8_t>& selected);
VoxelComponents ConnectedComponents(const VoxelCells& cells, const std::vector<uint32_t>& voxels);

}  // namespace semap
