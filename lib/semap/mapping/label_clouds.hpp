// The label clouds of the hysteresis method, kept over one shared VoxelMap:
// each voxel carries one membership bit per selected label. Adding a frame to
// a label sets the bits of the voxels the frame touched; cropping clears the
// bits of voxels inside a box. Memory is one bit per voxel and label, so it
// stays bounded however many frames are added.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "semap/mapping/voxel_map.hpp"

namespace semap {

/// A box given in a frame F (world for AABB, camera for OBB): a point p_W is
/// inside when T_F_W * p_W lies in [min, max] on every axis.
struct CropRegion {
  Eigen::Isometry3f T_F_W = Eigen::Isometry3f::Identity();
  Eigen::Vector3f min = Eigen::Vector3f::Zero();  ///< [m]
  Eigen::Vector3f max = Eigen::Vector3f::Zero();  ///< [m]
};

/// The region of a box given in frame F, where T_W_F places F in the world.
/// An empty box gives a region that contains nothing.
CropRegion RegionOf(const Eigen::AlignedBox3f& box_F, const Eigen::Isometry3f& T_W_F);

/// The bounding box of `points_F` as a region.
CropRegion BoundingRegion(const ColorCloud& points_F, const Eigen::Isometry3f& T_W_F);

/// What one Crop() looked at.
struct CropReport {
  size_t runs_skipped = 0;     ///< runs of voxels (VoxelMap::kRangeBits) wholly outside the region
  size_t runs_whole = 0;       ///< ... wholly inside it: their members cleared without a position test
  size_t voxels_checked = 0;   ///< member voxels whose position was tested
};

class LabelClouds {
 public:
  explicit LabelClouds(int num_labels);

  int num_labels() const { return num_labels_; }

  /// Sets label `label`'s bit on every voxel in `voxels` (indices of `map`).
  void Add(int label, const std::vector<uint32_t>& voxels, const VoxelMap& map);

  /// Clears the bits of `labels` on every voxel of `map` inside `region`.
  /// Returns the number of (voxel, label) memberships removed. Labels whose
  /// cloud is empty cost nothing; the scan is over the map's voxels, never
  /// over past frames, and skips (or takes whole) each run of voxels whose
  /// key box lies wholly outside (inside) the region: a voxel's position
  /// lies in its voxel.
  size_t Crop(const std::vector<int>& labels, const CropRegion& region, const VoxelMap& map,
              CropReport* report = nullptr);

  bool Contains(uint32_t voxel, int label) const;
  size_t PointCount(int label) const { return counts_[label]; }

  /// Every label's member voxels (indices of the map, increasing), in one
  /// pass over the bits.
  std::vector<std::vector<uint32_t>> Members() const;

  /// The label's cloud: mean position and color of each member voxel.
  ColorCloud Extract(int label, const VoxelMap& map) const;

 private:
  void Grow(size_t voxels);

  int num_labels_;
  int words_;                        ///< 64-bit words per voxel
  std::vector<uint64_t> bits_;       ///< voxel-major membership bits
  std::vector<size_t> counts_;       ///< member voxels per label
};

}  // namespace semap
