// A sparse voxel map of the world frame W: every voxel that received a point
// keeps the mean position and mean color of its points. Insertion and lookup
// cost O(1) per point, so cost and memory grow with the mapped volume, not
// with the number of frames. Voxel (i, j, k) covers
// [i*voxel_m, (i+1)*voxel_m) x ... ; voxels are numbered densely in insertion
// order (0 .. size()-1) and never move, so per-voxel data can live in arrays.
// Voxels are grouped in blocks of 8^3 for locality (as voxblox/KinectFusion).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "semap/base/chunked.hpp"
#include "semap/io/rgbd.hpp"

namespace semap {

using VoxelKey = Eigen::Vector3i;

class VoxelMap {
 public:
  /// Throws UsageError("--voxel") unless 0 < voxel_m.
  explicit VoxelMap(double voxel_m);

  double voxel_m() const { return voxel_m_; }
  size_t size() const { return voxels_.size(); }
  /// Bytes held by the map's tables [B].
  size_t MemoryBytes() const;
  bool empty() const { return voxels_.size() == 0; }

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
  uint32_t Count(uint32_t index) const { return voxels_[index].count; }
  const VoxelKey& Key(uint32_t index) const { return voxels_[index].key; }
  /// The smallest and largest key on each axis over all voxels (the map's
  /// extent); undefined while the map is empty.
  const VoxelKey& min_key() const { return min_key_; }
  const VoxelKey& max_key() const { return max_key_; }

  /// All voxels as points (mean position and color).
  ColorCloud ToCloud() const;

 private:
  static constexpr int kBlockBits = 3;  ///< blocks of 8 x 8 x 8 voxels
  static constexpr int kBlockVoxels = 1 << (3 * kBlockBits);

  struct Voxel {
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();      ///< sum of positions [m]
    Eigen::Vector3f rgb_sum = Eigen::Vector3f::Zero();  ///< sum of colors
    uint32_t count = 0;
    uint32_t stamp = 0;  ///< Insert() call that last reported the voxel
    VoxelKey key = VoxelKey::Zero();
  };

  int32_t* FindOrAddBlock(const VoxelKey& block);
  const int32_t* FindBlock(const VoxelKey& block) const;

  double voxel_m_;
  float inv_voxel_;
  // Blocks in an open-addressing hash table (linear probing); each block is
  // a dense array of 512 voxel indices (-1 = empty), so consecutive pixels
  // of a frame, which fall into the same block, need no hashing.
  std::vector<uint64_t> slots_key_;
  std::vector<uint32_t> slots_block_;
  Chunked<int32_t, 20, true> block_voxels_;  ///< block * 512 + local -> voxel or -1
  Chunked<Voxel, 17, true> voxels_;  // 2^17 x 44 B = 5.8 MB: 4 % lost to 2 MB pages
  uint32_t insert_stamp_ = 0;
  VoxelKey min_key_ = VoxelKey::Constant(INT32_MAX), max_key_ = VoxelKey::Constant(INT32_MIN);
  std::vector<int32_t*> slot_of_point_;  ///< Insert() scratch
};

}  // namespace semap
