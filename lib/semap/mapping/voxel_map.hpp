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
#include <utility>
#include <vector>

#include "semap/base/chunked.hpp"
#include "semap/io/rgbd.hpp"

namespace semap {

using VoxelKey = Eigen::Vector3i;

/// Where the points of one Insert() were seen from, and how noisy their depth
/// is: the axial noise model sigma(z) = base + quad (z - offset)^2 of a
/// Kinect v1-like sensor (Nguyen et al. 2012; the defaults), z along the
/// optical axis.
struct SensorView {
  Eigen::Vector3f origin_W = Eigen::Vector3f::Zero();  ///< camera centre [m]
  Eigen::Vector3f axis_W = Eigen::Vector3f::UnitZ();   ///< optical axis, unit
  float merge_sigmas = 0.0f;       ///< search depth along the ray [sigma]; 0 = no search
  float sigma_base_m = 0.0012f;    ///< [m]
  float sigma_quad_per_m = 0.0019f;  ///< [1/m]
  float sigma_offset_m = 0.4f;     ///< [m]
};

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
  /// With a `view`, a point whose voxel is empty joins the nearest voxel that
  /// existed before this call on its viewing ray within merge_sigmas x
  /// sigma(z) (every voxel the ray crosses, by the distance at which the ray
  /// enters it; a tie goes to the camera's side), moved along the ray into it,
  /// so repeated views of a surface do not thicken it by the depth noise and
  /// every voxel's mean stays inside the voxel; only where no such voxel
  /// exists does the point start a voxel of its own. The search runs on
  /// `threads` threads; the map does not depend on their number.
  void Insert(const ColorCloud& points_W, std::vector<uint32_t>* touched = nullptr,
              const SensorView* view = nullptr, int threads = 1);

  /// A map of given voxels, as a map reads back the voxels it wrote
  /// (cloud.pcd): voxel i has exactly the mean position and colour of
  /// means[i], and samples[i] depth samples (Count(); 0, unknown, for every
  /// voxel when `samples` is empty). Two means in one voxel (rounding put a
  /// mean on its voxel's border) stay two voxels; Find() gives the first.
  /// Such a map takes no more points: Insert() throws Error. Throws Error
  /// when samples is neither empty nor of means.size().
  static VoxelMap FromVoxels(double voxel_m, const ColorCloud& means, std::vector<uint32_t> samples);

  /// Index of the voxel or -1.
  int64_t Find(const VoxelKey& key) const;
  bool Occupied(const VoxelKey& key) const { return Find(key) >= 0; }

  /// Mean position [m], mean color and number of points of voxel `index`.
  Eigen::Vector3f Position(uint32_t index) const;
  pcl::PointXYZRGB Point(uint32_t index) const;
  /// The depth samples that fell into voxel `index`.
  uint32_t Count(uint32_t index) const {
    return restored_counts_.empty() ? voxels_[index].bgr_count[3] : restored_counts_[index];
  }
  const VoxelKey& Key(uint32_t index) const { return voxels_[index].key; }
  /// The smallest and largest key on each axis over all voxels (the map's
  /// extent); undefined while the map is empty.
  const VoxelKey& min_key() const { return min_key_; }
  const VoxelKey& max_key() const { return max_key_; }

  /// All voxels as points (mean position and color).
  ColorCloud ToCloud() const;

  /// Voxels numbered in insertion order come in runs of 2^kRangeBits
  /// consecutive indices (the last one shorter); each run keeps the smallest
  /// and largest key of its voxels, so a query over a region can skip or
  /// take a whole run without looking at its voxels (LabelClouds::Crop).
  static constexpr int kRangeBits = 12;
  size_t ranges() const { return range_lo_.size(); }
  const VoxelKey& range_lo(size_t r) const { return range_lo_[r]; }
  const VoxelKey& range_hi(size_t r) const { return range_hi_[r]; }

 private:
  static constexpr int kBlockBits = 3;  ///< blocks of 8 x 8 x 8 voxels
  static constexpr int kBlockVoxels = 1 << (3 * kBlockBits);

  struct Voxel {
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();  ///< sum of positions [m]
    /// Sums of blue, green and red (exact integers, below 2^32 for up to
    /// 16.8 M points), and the number of points.
    uint32_t bgr_count[4] = {0, 0, 0, 0};
    uint32_t stamp = 0;  ///< Insert() call that last reported the voxel
    VoxelKey key = VoxelKey::Zero();
  };

  int32_t* FindOrAddBlock(const VoxelKey& block);
  /// Appends `voxel` (the map's extent and the key boxes of its runs take in
  /// voxel.key); returns its index. The caller points its slot at it.
  uint32_t AddVoxel(const Voxel& voxel);
  const int32_t* FindBlock(const VoxelKey& block) const;
  struct CachedBlock {
    VoxelKey block;
    int32_t* slots;  ///< nullptr = block absent
  };
  /// Blocks used recently, direct-mapped by 4 low bits of each block
  /// coordinate (a region of 16^3 blocks without collisions).
  using BlockCache = std::vector<CachedBlock>;
  static constexpr int kCacheBits = 4;
  static void ResetCache(BlockCache& cache);
  /// The cache's entry for `block`, looked up (and with `add` made) on a miss.
  CachedBlock& LookUpBlock(BlockCache& cache, const VoxelKey& block, bool add);
  /// The slot of a voxel that existed before this Insert() on the ray of p_W
  /// within the view's noise band (nearest first), or nullptr; `moved_W`
  /// receives the point moved along its ray into that voxel. Only reads the
  /// map (so threads may search at once, each with a cache of its own).
  int32_t* SlotAlongRay(const Eigen::Vector3f& p_W, const SensorView& view, BlockCache& cache,
                        Eigen::Vector3f* moved_W);
  /// Insert() with a view: each point's voxel that existed before the call,
  /// its own or one on its ray (found_, moved_), on `threads` threads.
  void SearchAlongRays(const ColorCloud& points_W, const SensorView& view, int threads);

  double voxel_m_;
  float inv_voxel_;
  // Blocks in an open-addressing hash table (linear probing); each block is
  // a dense array of 512 voxel indices (-1 = empty), so consecutive pixels
  // of a frame, which fall into the same block, need no hashing.
  std::vector<uint64_t> slots_key_;
  std::vector<uint32_t> slots_block_;
  Chunked<int32_t, 20, true> block_voxels_;  ///< block * 512 + local -> voxel or -1
  Chunked<Voxel, 17, true> voxels_;  // 2^17 x 44 B = 5.8 MB: 4 % lost to 2 MB alignment
  uint32_t insert_stamp_ = 0;
  /// Count() of a map made by FromVoxels (empty otherwise).
  std::vector<uint32_t> restored_counts_;
  bool restored_ = false;
  VoxelKey min_key_ = VoxelKey::Constant(INT32_MAX), max_key_ = VoxelKey::Constant(INT32_MIN);
  std::vector<VoxelKey> range_lo_, range_hi_;  ///< key box of each run of 2^kRangeBits voxels
  /// Insert() scratch: the points in order as runs of consecutive points in
  /// one voxel, each with the voxel's slot and the index past its last point
  /// (runs_[0] is a sentinel with no slot).
  struct Run {
    int32_t* slot;
    uint32_t end;
  };
  std::vector<Run> runs_;
  /// Insert() scratch: the blocks of the points, reset by every Insert().
  BlockCache block_cache_;
  /// Insert() scratch of the ray search: each point's voxel that existed
  /// before (its slot, or nullptr), the points moved along their ray (in
  /// point order), and each search thread's block cache and moved points.
  std::vector<int32_t*> found_;
  std::vector<std::pair<uint32_t, Eigen::Vector3f>> moved_;
  std::vector<BlockCache> search_caches_;
  std::vector<std::vector<std::pair<uint32_t, Eigen::Vector3f>>> search_moved_;
};

}  // namespace semap
