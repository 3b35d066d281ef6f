// The geometry of an object from its voxels: the centroid of its surface
// and its boxes, axis-aligned and oriented.
#pragma once

#include <cstdint>
#include <vector>

#include "semap/mapping/voxel_map.hpp"
#include "semap/objects/map_objects.hpp"

namespace semap {

/// Sets `o`'s centroid, aabb and obb from its voxels. The centroid is that
/// of its surface: each voxel weighted by 1 / the object's voxels in the
/// 6 cm cube of 2 cm cells around it (depth noise spreads a surface over
/// several voxels, more the farther it was seen, so each patch counts by its
/// area), over the voxels into which at least `centroid_min_samples` depth
/// samples fell (map.Count) (a noise voxel that the labels of its segment took in does
/// not pull it; all of them when fewer than 10 qualify; 0 = all). The boxes
/// hold every voxel's mean position: axis-aligned, and oriented along the
/// principal axes of their covariance (a right-handed frame).
void SetGeometry(const VoxelMap& map, MapObject& o, uint32_t centroid_min_samples);

}  // namespace semap
