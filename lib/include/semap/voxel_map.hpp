// A sparse voxel map of the world frame W: every voxel that received a point
// keeps the mean position and mean color of its points. Insertion and lookup
// cost O(1) per point, so cost and memory grow with the mapped volume, not
// with the number of frames. Voxel (i, j, k) covers
// [i*voxel_m, (i+1)*voxel_m) x ... ; voxels are numbered densely in insertion
// order (0 .. size()-1) and never move, so per-voxel data can live in arrays.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "semap/rgbd.hpp"

namespace semap {

using VoxelKey = Eigen::Vector3i;

class VoxelMap {
 public:
  /// Throws UsageError("--voxel") unless 0 < voxel_m.
  explicit VoxelMap(double voxel_m);

  double voxel_m() const { return voxel_m_; }
  size_t size() const { return count_.size(); }
  bool empty() const { return count_.empty(); }

  VoxelKey KeyOf(const Eigen::Vector3f& p_W) const;
  /// Centre of the voxel `key` [m].
  Eigen::Vector3f CenterOf(const VoxelKey& key) const;

  /// Adds points given in the world frame. When `touched` is given, it
  /// receives the index of every voxel the points fell into, each once.
  void Insert(const ColorCloud& points_W, std::vector<uint32_t>* touched = nullptr);

  /// Index of the voxel or -1.
  int64_t Find(const VoxelKey& key) const;
  bool Occupied(const VoxelKey& key) const { return Find(key) >= 0; }

  /// Mean position [m], mean color and number of points of voxel `index`.
  Eigen::Vector3f Position(uint32_t index) const;
  pcl::PointXYZRGB Point(uint32_t index) const;
  uint32_t Count(uint32_t index) const { return count_[index]; }
  const VoxelKey& Key(uint32_t index) const { return keys_[index]; }

  /// All voxels as points (mean position and color).
  ColorCloud ToCloud() const;

 private:
  uint32_t FindOrAdd(const VoxelKey& key);

  double voxel_m_;
  float inv_voxel_;
  // Open-addressing hash table (linear probing) of packed keys -> index.
  std::vector<uint64_t> slots_key_;
  std::vector<uint32_t> slots_index_;
  // Per-voxel data, indexed by voxel number.
  std::vector<VoxelKey> keys_;
  std::vector<Eigen::Vector3f> sum_;     ///< sum of positions [m]
  std::vector<Eigen::Vector3f> rgb_sum_; ///< sum of colors
  std::vector<uint32_t> count_;
  std::vector<uint32_t> stamp_;  ///< Insert() call that last reported the voxel
  uint32_t insert_stamp_ = 0;
};

}  // namespace semap
