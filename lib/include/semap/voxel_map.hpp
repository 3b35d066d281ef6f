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
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

#include "semap/rgbd.hpp"

namespace semap {

using VoxelKey = Eigen::Vector3i;

/// madvise(MADV_HUGEPAGE) where available; no effect otherwise.
void AdviseHugePages(void* p, size_t bytes);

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

  /// An array that grows in fixed chunks: elements never move and growth
  /// never copies (a std::vector's doubling copy dominated integration).
  template <typename T, int kChunkBits>
  class Chunked {
   public:
    size_t size() const { return size_; }
    T& operator[](size_t i) { return chunks_[i >> kChunkBits][i & kMask]; }
    const T& operator[](size_t i) const { return chunks_[i >> kChunkBits][i & kMask]; }
    /// Appends `n` copies of `value`; returns the index of the first.
    size_t Append(size_t n, const T& value) {
      const size_t first = size_;
      for (size_t k = 0; k < n; ++k) {
        if ((size_ & kMask) == 0) chunks_.emplace_back(AllocateChunk());
        new (&chunks_.back()[size_ & kMask]) T(value);
        ++size_;
      }
      return first;
    }
    size_t capacity() const { return chunks_.size() * (kMask + 1); }

   private:
    static_assert(std::is_trivially_destructible_v<T>, "chunks are freed without destructors");
    static constexpr size_t kMask = (size_t{1} << kChunkBits) - 1;
    struct Free {
      void operator()(T* p) const { std::free(p); }
    };
    /// Raw storage for one chunk, in transparent huge pages where the kernel
    /// offers them (first-touch page faults were a fifth of integration time).
    static T* AllocateChunk() {
      constexpr size_t kHuge = size_t{2} << 20;
      const size_t bytes = ((kMask + 1) * sizeof(T) + kHuge - 1) / kHuge * kHuge;
      void* p = std::aligned_alloc(kHuge, bytes);
      if (!p) throw std::bad_alloc();
      AdviseHugePages(p, bytes);
      return static_cast<T*>(p);
    }
    std::vector<std::unique_ptr<T[], Free>> chunks_;
    size_t size_ = 0;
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
  Chunked<int32_t, 20> block_voxels_;  ///< block * 512 + local -> voxel or -1
  Chunked<Voxel, 17> voxels_;  // 2^17 x 44 B = 5.8 MB: 4 % lost to 2 MB pages
  uint32_t insert_stamp_ = 0;
  std::vector<int32_t*> slot_of_point_;  ///< Insert() scratch
};

}  // namespace semap
