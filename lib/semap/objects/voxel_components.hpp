// Connected components over a subset of a VoxelMap's voxels, on a coarse grid
// of cells of `cell_voxels`^3 voxels: two selected voxels are connected when
// their cells are equal or 26-neighbours, so gaps of up to one cell (holes in
// a depth-sensed surface) do not split a surface, and parts more than two
// cells apart never join. Exact, linear in the selected voxels, and
// deterministic: components are numbered in the order of their first voxel.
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

/// Components of the voxels i of `map` with selected[i] != 0 (selected has
/// map.size() entries; throws Error otherwise). cell_voxels >= 1.
VoxelComponents ConnectedComponents(const VoxelMap& map, const std::vector<uint8_t>& selected, int cell_voxels);

/// The same for a list of voxel indices (increasing): the component of
/// voxels[k] is component_of[k] (component_of has voxels.size() entries).
VoxelComponents ConnectedComponents(const VoxelMap& map, const std::vector<uint32_t>& voxels, int cell_voxels);

}  // namespace semap
