// Beam casting of the posts method (Sec. IV-B): the pixels of a detector box
// that cast beams, and the voxel walk from the camera centre to the first
// occupied voxel of the map. Distances in metres, frame W; pixels as in
// camera.hpp.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "semap/io/detections.hpp"
#include "semap/mapping/voxel_map.hpp"

namespace semap {

/// Amanatides-Woo voxel traversal from `origin_W` along `direction_W` (any
/// length > 0): visits every voxel the ray passes through, in order, starting
/// with the origin's voxel, up to ray length max_range_m, clipped to the map's
/// extent (no voxel lies outside it; a ray from outside starts where it enters
/// it), so the steps are bounded by the extent. Returns the index of the first
/// occupied voxel or -1. `visited` (optional) receives the keys.
int64_t CastBeam(const VoxelMap& map_W, const Eigen::Vector3d& origin_W, const Eigen::Vector3d& direction_W,
                 double max_range_m, std::vector<VoxelKey>* visited = nullptr);

/// Pixels (u, v) of the beams of a box: the centre for K = 1, else a K x K
/// grid of cell centres of the box trimmed by box_shrink on each side.
std::vector<Eigen::Vector2d> BeamPixels(const BoxDetection& box, int beams, double box_shrink);

}  // namespace semap
