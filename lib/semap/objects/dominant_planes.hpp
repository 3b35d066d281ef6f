// The dominant planes of a map: floor, walls and ceiling, the surfaces that
// join every object to every other. Planes are found by RANSAC (PCL's plane
// model and RANSAC, as SACSegmentation runs them) on a sample of the map's
// voxels, one after another; the voxels near a plane are split into
// connected pieces, and a piece is
// dominant when it spans at least min_extent_m along both of its in-plane
// axes (a desk top, a shelf or a door leaf does not; a wall does), or lies
// in a wall (not horizontal) with a dominant piece: the objects in front of
// a wall part it into pieces. Distances
// in metres, in the map's world frame W.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "semap/mapping/voxel_map.hpp"
#include "semap/objects/voxel_components.hpp"

namespace semap {

struct PlaneConfig {
  double distance_m = 0.02;     ///< a voxel this close to a plane lies on it [m] (--plane-distance)
  double min_extent_m = 1.5;    ///< a dominant piece spans this along both in-plane axes [m] (--plane-extent)
  int max_planes = 12;          ///< RANSAC planes looked for [-]
  int sample_voxels = 8000;     ///< RANSAC runs on an even sample of at most this many voxels [-]
  int ransac_iterations = 200;  ///< per plane [-]
  double min_share = 0.02;      ///< a RANSAC plane with fewer sample inliers than this share ends the search [-]
  int cell_voxels = 3;          ///< connectivity of a plane's pieces (voxel_components.hpp) [voxels]
  /// The map's z is up (ground-truth poses, or ICP from a given first pose):
  /// the floor is found on the voxels' heights (DominantPlanes::floor_z_m),
  /// and every piece of a wall with a dominant piece is dominant; false for
  /// a map in its first camera's frame (z is its viewing axis).
  bool z_up = true;
};

/// Throws UsageError naming the flag.
void Validate(const PlaneConfig& config);

struct DominantPlane {
  Eigen::Vector4f coefficients = Eigen::Vector4f::Zero();  ///< n.x n.y n.z d, |n| = 1, n.p + d = 0
  size_t voxels = 0;                                       ///< voxels of its dominant pieces
};

struct DominantPlanes {
  std::vector<DominantPlane> planes;
  std::vector<int16_t> plane_of;  ///< per map voxel: index into planes, -1 = on none
  size_t voxels_on_planes = 0;
  /// The floor: the lowest level z = floor_z_m (the world's z is up) that
  /// holds at least 3 % of the map's voxels within distance_m, with at most
  /// 2 % of them 0.1 m or more below it; NaN = none. Found
  /// on the voxels' heights, not by RANSAC: with a floor of 5-10 % of a
  /// room's voxels, 200 RANSAC iterations draw three floor voxels together
  /// with a chance of only 18-55 %, and the floor is then no dominant plane.
  float floor_z_m = std::numeric_limits<float>::quiet_NaN();
  float distance_m = 0.0f;  ///< PlaneConfig::distance_m [m]
};

/// A plane (n.x n.y n.z d, |n| = 1) whose normal lies within 30 degrees of
/// the world's z axis (the map's up: a floor, a ceiling, a table top).
bool IsHorizontal(const Eigen::Vector4f& plane);

/// Whether p_W lies at most distance_m above the floor's level, or below it
/// (anywhere on it, also off its dominant pieces: the floor under a desk,
/// between chairs; below it, only depth noise); false without a floor.
bool NearFloor(const DominantPlanes& planes, const Eigen::Vector3f& p_W);

/// The floor's height among points of a map (DominantPlanes::floor_z_m).
float FindFloorHeight(const std::vector<Eigen::Vector3f>& points_W, float distance_m);

/// Deterministic (a fixed RANSAC seed). An empty map gives no planes.
DominantPlanes FindDominantPlanes(const VoxelMap& map, const PlaneConfig& config = {});
/// The same with the map's cells of config.cell_voxels found beforehand
/// (FindVoxelCells; throws Error for other cells).
DominantPlanes FindDominantPlanes(const VoxelMap& map, const VoxelCells& cells, const PlaneConfig& config = {});

}  // namespace semap
