#include "semap/mapping/voxel_map.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>

#include "semap/base/cell_key.hpp"
#include "semap/base/error.hpp"
#include "semap/base/lanes.hpp"
#include "semap/base/parallel_for.hpp"

namespace semap {

namespace {

constexpr uint64_t kEmpty = ~uint64_t{0};

}  // namespace

VoxelMap::VoxelMap(double voxel_m) : voxel_m_(voxel_m), inv_voxel_(static_cast<float>(1.0 / voxel_m)) {
  if (!(voxel_m > 0) || !std::isfinite(voxel_m)) throw UsageError("--voxel", "must be a positive size in m");
  slots_key_.assign(1 << 12, kEmpty);
  slots_block_.assign(1 << 12, 0);
}

namespace {

/// floor(xyz * inv_voxel) of lanes 0-2 (lane 3 of xyz must be finite):
/// truncated, minus one where truncation rounded up (no libm call: x86-64
/// without SSE4.1 has no inline floor).
inline VoxelKey FloorKey(Float4 xyz, Float4 inv_voxel) {
  xyz *= inv_voxel;
  const Int4 truncated = __builtin_convertvector(xyz, Int4);
  const Int4 key = truncated + (xyz < __builtin_convertvector(truncated, Float4));  // true lanes are -1
  return VoxelKey(key[0], key[1], key[2]);
}

/// The voxel key of `p` as KeyOf computes it; the fourth float (PCL's
/// padding) is read as 0 whatever it holds, so no NaN is ever converted.
inline VoxelKey KeyOfPoint(const pcl::PointXYZRGB& p, Float4 inv_voxel) {
  Int4 bits;
  std::memcpy(&bits, p.data, sizeof(bits));
  bits &= Int4{-1, -1, -1, 0};
  Float4 xyz;
  std::memcpy(&xyz, &bits, sizeof(xyz));
  return FloorKey(xyz, inv_voxel);
}

/// The point's color as lanes (b, g, r, 1): one add sums colors and count.
inline Uint4 ColorAndOne(const pcl::PointXYZRGB& p) {
  Byte4 bgra;
  std::memcpy(&bgra, &p.rgba, sizeof(bgra));
  bgra[3] = 1;
  return __builtin_convertvector(bgra, Uint4);
}

}  // namespace

VoxelKey VoxelMap::KeyOf(const Eigen::Vector3f& p_W) const {
  return FloorKey(Float4{p_W.x(), p_W.y(), p_W.z(), 0.0f}, Float4{inv_voxel_, inv_voxel_, inv_voxel_, 0.0f});
}

Eigen::Vector3f VoxelMap::CenterOf(const VoxelKey& key) const {
  return (key.cast<float>() + Eigen::Vector3f::Constant(0.5f)) * static_cast<float>(voxel_m_);
}

namespace {

// Block of a voxel key (arithmetic shift floors negative keys) and the
// voxel's index inside it.
inline VoxelKey BlockOf(const VoxelKey& key, int bits) {
  return VoxelKey(key.x() >> bits, key.y() >> bits, key.z() >> bits);
}
inline int LocalOf(const VoxelKey& key, int bits) {
  const int mask = (1 << bits) - 1;
  return ((key.x() & mask) << (2 * bits)) | ((key.y() & mask) << bits) | (key.z() & mask);
}

}  // namespace

const int32_t* VoxelMap::FindBlock(const VoxelKey& block) const {
  const uint64_t packed = PackCell(block);
  const size_t mask = slots_key_.size() - 1;
  for (size_t i = MixBits(packed) & mask;; i = (i + 1) & mask) {
    if (slots_key_[i] == packed) return &block_voxels_[static_cast<size_t>(slots_block_[i]) * kBlockVoxels];
    if (slots_key_[i] == kEmpty) return nullptr;
  }
}

int32_t* VoxelMap::FindOrAddBlock(const VoxelKey& block) {
  const size_t blocks = block_voxels_.size() / kBlockVoxels;
  if (2 * (blocks + 1) > slots_key_.size()) {  // load factor < 1/2
    std::vector<uint64_t> old_keys(slots_key_.size() * 2, kEmpty);
    std::vector<uint32_t> old_blocks(slots_key_.size() * 2, 0);
    old_keys.swap(slots_key_);
    old_blocks.swap(slots_block_);
    const size_t mask = slots_key_.size() - 1;
    for (size_t s = 0; s < old_keys.size(); ++s) {
      if (old_keys[s] == kEmpty) continue;
      size_t i = MixBits(old_keys[s]) & mask;
      while (slots_key_[i] != kEmpty) i = (i + 1) & mask;
      slots_key_[i] = old_keys[s];
      slots_block_[i] = old_blocks[s];
    }
  }
  const uint64_t packed = PackCell(block);
  const size_t mask = slots_key_.size() - 1;
  size_t i = MixBits(packed) & mask;
  for (; slots_key_[i] != kEmpty; i = (i + 1) & mask) {
    if (slots_key_[i] == packed) return &block_voxels_[static_cast<size_t>(slots_block_[i]) * kBlockVoxels];
  }
  slots_key_[i] = packed;
  slots_block_[i] = static_cast<uint32_t>(blocks);
  // A chunk holds a whole number of blocks, so a block's slots are contiguous.
  return &block_voxels_[block_voxels_.Append(kBlockVoxels, -1)];
}

int64_t VoxelMap::Find(const VoxelKey& key) const {
  const int32_t* block = FindBlock(BlockOf(key, kBlockBits));
  return block ? block[LocalOf(key, kBlockBits)] : -1;
}

void VoxelMap::ResetCache(BlockCache& cache) {
  cache.assign(size_t{1} << (3 * kCacheBits), CachedBlock{VoxelKey::Constant(INT32_MIN), nullptr});
}

VoxelMap::CachedBlock& VoxelMap::LookUpBlock(BlockCache& cache, const VoxelKey& block, bool add) {
  constexpr int kCacheMask = (1 << kCacheBits) - 1;
  CachedBlock& cached = cache[(block.x() & kCacheMask) | (block.y() & kCacheMask) << kCacheBits |
                              (block.z() & kCacheMask) << (2 * kCacheBits)];
  if (block != cached.block) {
    cached.block = block;
    cached.slots = add ? FindOrAddBlock(block) : const_cast<int32_t*>(FindBlock(block));
  }
  return cached;
}

namespace {

/// One direction of a walk through the voxels a ray crosses, in order
/// (Amanatides and Woo's traversal), from the voxel of its start, in voxel
/// units (the voxel of key k is [k, k + 1) on each axis). It keeps the
/// voxel's place in its block of 2^kBits voxels per side, so that a block is
/// looked up only when the walk enters it.
template <int kBits>
struct RayWalk {
  static constexpr int kMask = (1 << kBits) - 1;
  VoxelKey key;
  int local;               ///< index of `key` in its block
  bool new_block = false;  ///< the last Advance() entered another block
  float entry = 0.0f;      ///< distance from the start at which the ray entered `key`
  float leave;             ///< ... and leaves it: the smallest of `next`
  float next[3];           ///< distance from the start to the next border on each axis
  const float* delta;      ///< distance between borders on each axis (infinite: parallel)
  int step[3];             ///< +1 or -1 on each axis
  int local_step[3];       ///< the change of `local` for a step on each axis
  int first[3];            ///< key & kMask on entering a block on each axis

  /// `up[a]`: the walk goes towards larger keys on axis a.
  RayWalk(const Eigen::Vector3f& start, const VoxelKey& start_key, const bool up[3], const float delta_in[3])
      : key(start_key), local(LocalOf(start_key, kBits)), delta(delta_in) {
    for (int a = 0; a < 3; ++a) {
      step[a] = up[a] ? 1 : -1;
      local_step[a] = step[a] * (1 << ((2 - a) * kBits));
      first[a] = up[a] ? 0 : kMask;
      const float to_border = up[a] ? static_cast<float>(key[a] + 1) - start[a] : start[a] - static_cast<float>(key[a]);
      next[a] = std::isfinite(delta[a]) ? to_border * delta[a] : delta[a];
    }
    leave = Nearest();
  }
  float Nearest() const { return std::min(next[0], std::min(next[1], next[2])); }
  /// Enters the next voxel.
  void Advance() {
    // The axis whose border comes first (the lowest on a tie).
    const int a = next[0] <= next[1] ? (next[0] <= next[2] ? 0 : 2) : (next[1] <= next[2] ? 1 : 2);
    entry = leave;
    key[a] += step[a];
    new_block = (key[a] & kMask) == first[a];
    local = new_block ? LocalOf(key, kBits) : local + local_step[a];
    next[a] += delta[a];
    leave = Nearest();
  }
  /// Moves to the last voxel of the current block on the ray, without
  /// visiting those between: the next Advance() enters another block.
  void SkipToBlockEnd() {
    int left[3];  // borders on each axis before the block's own
    float block_end = std::numeric_limits<float>::infinity();  // where the ray leaves the block
    for (int a = 0; a < 3; ++a) {
      left[a] = step[a] > 0 ? kMask - (key[a] & kMask) : key[a] & kMask;
      if (std::isfinite(delta[a])) block_end = std::min(block_end, next[a] + static_cast<float>(left[a]) * delta[a]);
    }
    for (int a = 0; a < 3; ++a) {
      if (!(next[a] < block_end)) continue;
      const int crossed = std::min(left[a], static_cast<int>(std::ceil((block_end - next[a]) / delta[a])));
      key[a] += step[a] * crossed;
      next[a] += static_cast<float>(crossed) * delta[a];
    }
    local = LocalOf(key, kBits);
    leave = Nearest();
  }
};

}  // namespace

int32_t* VoxelMap::SlotAlongRay(const Eigen::Vector3f& p_W, const SensorView& view, BlockCache& cache,
                                Eigen::Vector3f* moved_W) {
  const Eigen::Vector3f ray = p_W - view.origin_W;
  const float z = ray.dot(view.axis_W);
  const float range = ray.norm();
  if (!(z > 0) || !(range > 0)) return nullptr;
  const float sigma = view.sigma_base_m + view.sigma_quad_per_m * (z - view.sigma_offset_m) * (z - view.sigma_offset_m);
  // The band searched on each side [voxels], bounded whatever the model says.
  constexpr float kMaxBand = 24.0f;
  const float band = std::min(kMaxBand, view.merge_sigmas * sigma * inv_voxel_);
  if (!(band >= 0.0f)) return nullptr;
  const Eigen::Vector3f direction = ray / range;
  bool away[3], towards[3];  // the walk away from the camera goes up on axis a; the other one down
  float delta[3];
  for (int a = 0; a < 3; ++a) {
    away[a] = direction[a] > 0, towards[a] = !away[a];
    delta[a] = direction[a] != 0 ? 1.0f / std::abs(direction[a]) : std::numeric_limits<float>::infinity();
  }
  const Eigen::Vector3f start = p_W * inv_voxel_;
  const VoxelKey start_key = KeyOf(p_W);
  RayWalk<kBlockBits> walks[2] = {{start, start_key, towards, delta}, {start, start_key, away, delta}};
  // The block of each walk's voxel, or nullptr where there is none (the
  // search runs before this call makes blocks), which the walk then crosses
  // without looking at its voxels.
  const int32_t* blocks[2];
  blocks[0] = blocks[1] = LookUpBlock(cache, BlockOf(start_key, kBlockBits), false).slots;
  for (;;) {
    // The nearer of the two next voxels; a tie goes to the camera's side.
    const int side = walks[1].leave < walks[0].leave ? 1 : 0;
    RayWalk<kBlockBits>& walk = walks[side];
    if (!(walk.leave <= band)) return nullptr;  // the nearer one is past the band: so is the other
    walk.Advance();
    if (walk.new_block) blocks[side] = LookUpBlock(cache, BlockOf(walk.key, kBlockBits), false).slots;
    if (!blocks[side]) {
      walk.SkipToBlockEnd();
      continue;
    }
    int32_t* const slot = const_cast<int32_t*>(blocks[side]) + walk.local;
    if (*slot < 0) continue;
    // Moved to the middle of the ray's chord through the voxel; should
    // rounding put that outside (a chord through a corner), to its centre.
    const float along = 0.5f * (walk.entry + walk.leave) * static_cast<float>(voxel_m_) * (side ? 1.0f : -1.0f);
    *moved_W = p_W + along * direction;
    if (KeyOf(*moved_W) != walk.key) *moved_W = CenterOf(walk.key);
    return slot;
  }
}

void VoxelMap::SearchAlongRays(const ColorCloud& points_W, const SensorView& view, int threads) {
  const size_t n = points_W.size();
  const pcl::PointXYZRGB* const points = points_W.points.data();
  const Float4 inv_voxel = {inv_voxel_, inv_voxel_, inv_voxel_, 0.0f};
  threads = std::max(1, threads);
  found_.resize(n);
  search_caches_.resize(static_cast<size_t>(threads));
  search_moved_.resize(static_cast<size_t>(threads));
  for (auto& moved : search_moved_) moved.clear();
  // Only reads the map: the blocks and voxels this call makes come after.
  ParallelFor(threads, n, [&](int part, size_t begin, size_t end) {
    BlockCache& cache = search_caches_[static_cast<size_t>(part)];
    ResetCache(cache);
    auto& moved = search_moved_[static_cast<size_t>(part)];
    for (size_t i = begin; i < end; ++i) {
      const VoxelKey key = KeyOfPoint(points[i], inv_voxel);
      int32_t* const block_slots = LookUpBlock(cache, BlockOf(key, kBlockBits), false).slots;
      int32_t* slot = block_slots ? block_slots + LocalOf(key, kBlockBits) : nullptr;
      if (!slot || *slot < 0) {
        Eigen::Vector3f along;
        slot = SlotAlongRay(points[i].getVector3fMap(), view, cache, &along);
        if (slot) moved.push_back({static_cast<uint32_t>(i), along});
      }
      found_[i] = slot;
    }
  });
  moved_.clear();  // the parts are consecutive ranges of points: in point order
  for (const auto& part : search_moved_) moved_.insert(moved_.end(), part.begin(), part.end());
}

uint32_t VoxelMap::AddVoxel(const Voxel& voxel) {
  min_key_ = min_key_.cwiseMin(voxel.key);
  max_key_ = max_key_.cwiseMax(voxel.key);
  const size_t index = voxels_.Append(1, voxel);
  const size_t range = index >> kRangeBits;
  if (range == range_lo_.size()) {
    range_lo_.push_back(voxel.key);
    range_hi_.push_back(voxel.key);
  } else {
    range_lo_[range] = range_lo_[range].cwiseMin(voxel.key);
    range_hi_[range] = range_hi_[range].cwiseMax(voxel.key);
  }
  return static_cast<uint32_t>(index);
}

VoxelMap VoxelMap::FromVoxels(double voxel_m, const ColorCloud& means, std::vector<uint32_t> samples) {
  if (!samples.empty() && samples.size() != means.size()) {
    throw Error("VoxelMap::FromVoxels: " + std::to_string(samples.size()) + " sample counts for " +
                std::to_string(means.size()) + " voxels");
  }
  VoxelMap map(voxel_m);
  const Float4 inv_voxel = {map.inv_voxel_, map.inv_voxel_, map.inv_voxel_, 0.0f};
  for (const pcl::PointXYZRGB& p : means.points) {
    // A mean of one point: its position and colour are those of the mean.
    Voxel voxel;
    voxel.sum = p.getVector3fMap();
    const Uint4 color_and_one = ColorAndOne(p);
    std::memcpy(voxel.bgr_count, &color_and_one, sizeof(voxel.bgr_count));
    voxel.key = KeyOfPoint(p, inv_voxel);
    const uint32_t index = map.AddVoxel(voxel);
    int32_t& slot = map.FindOrAddBlock(BlockOf(voxel.key, kBlockBits))[LocalOf(voxel.key, kBlockBits)];
    if (slot < 0) slot = static_cast<int32_t>(index);
  }
  map.restored_counts_ = samples.empty() ? std::vector<uint32_t>(means.size(), 0) : std::move(samples);
  map.restored_ = true;
  return map;
}

void VoxelMap::Insert(const ColorCloud& points_W, std::vector<uint32_t>* touched, const SensorView* view,
                      int threads) {
  if (restored_) throw Error("VoxelMap::Insert: a map made from its voxels (FromVoxels) takes no more points");
  if (touched) touched->clear();
  ++insert_stamp_;
  const size_t n = points_W.size();
  const bool search = view && view->merge_sigmas > 0;
  if (search) {
    SearchAlongRays(points_W, *view, threads);
  } else {
    moved_.clear();
  }
  // Pass 1: the voxel slot of every point, as runs of consecutive points in
  // one voxel. Depth noise makes consecutive pixels alternate between
  // neighbouring blocks, and the next rows of the image come back to the
  // same blocks, so blocks are looked up in a small cache first.
  ResetCache(block_cache_);
  runs_.resize(n + 1);
  runs_[0] = {nullptr, 0};  // a sentinel before the first run: the runs are 1 .. last_run
  size_t last_run = 0;
  const Float4 inv_voxel = {inv_voxel_, inv_voxel_, inv_voxel_, 0.0f};
  // Raw pointers: writes through them cannot alias the vectors' own members,
  // so the loops do not reload those.
  const pcl::PointXYZRGB* const points = points_W.points.data();
  Run* const runs = runs_.data();
  for (size_t i = 0; i < n; ++i) {
    int32_t* slot = search ? found_[i] : nullptr;
    if (!slot) {  // with the search: a point that starts a voxel, and its block where it is new
      const VoxelKey key = KeyOfPoint(points[i], inv_voxel);
      slot = LookUpBlock(block_cache_, BlockOf(key, kBlockBits), true).slots + LocalOf(key, kBlockBits);
    }
    // A new run where the slot changes, without a branch (depth noise makes
    // that random: a mispredicted branch per point cost a quarter of pass 1).
    last_run += slot != runs[last_run].slot;
    runs[last_run] = {slot, static_cast<uint32_t>(i + 1)};
  }
  // Pass 2: accumulate, run by run. The voxels are scattered in memory, so
  // the slots and then the voxels of runs far enough ahead to hide a memory
  // access are prefetched (both cache lines of a voxel).
  constexpr size_t kSlotAhead = 64, kVoxelAhead = 32;
  size_t next_moved = 0;
  size_t moved_at = moved_.empty() ? n : moved_[0].first;  // the next moved point
  size_t first = 0;
  uint32_t* reported = nullptr;  // the touched voxels: at most one per run
  size_t n_reported = 0;
  if (touched) touched->resize(last_run), reported = touched->data();
  for (size_t r = 1; r <= last_run; ++r) {
    if (r + kSlotAhead <= last_run) __builtin_prefetch(runs[r + kSlotAhead].slot);
    if (r + kVoxelAhead <= last_run) {
      const int32_t ahead = *runs[r + kVoxelAhead].slot;
      if (ahead >= 0) {
        const char* line = reinterpret_cast<const char*>(&voxels_[static_cast<size_t>(ahead)]);
        __builtin_prefetch(line, 1);
        __builtin_prefetch(line + sizeof(Voxel) - 1, 1);
      }
    }
    const size_t end = runs[r].end;
    int32_t& slot = *runs[r].slot;
    if (slot < 0) {
      Voxel fresh;
      fresh.key = KeyOfPoint(points[first], inv_voxel);
      slot = static_cast<int32_t>(AddVoxel(fresh));
    }
    Voxel& voxel = voxels_[static_cast<size_t>(slot)];
    // A per-voxel stamp marks voxels already reported in this call, so the
    // cost stays proportional to the points inserted, not to the map.
    if (reported) {
      reported[n_reported] = static_cast<uint32_t>(slot);
      n_reported += voxel.stamp != insert_stamp_;  // no branch either: a first visit is random
      voxel.stamp = insert_stamp_;
    }
    // The positions are added one by one in point order (the sums do not
    // depend on how points form runs); colors and count are integers.
    Eigen::Vector3f sum = voxel.sum;
    Uint4 bgr_count;
    std::memcpy(&bgr_count, voxel.bgr_count, sizeof(bgr_count));
    size_t i = first;
    do {  // a run holds at least one point
      const auto& p = points[i];
      if (i == moved_at) {
        sum += moved_[next_moved++].second;  // moved along its ray into the voxel: the mean stays inside
        moved_at = next_moved < moved_.size() ? moved_[next_moved].first : n;
      } else {
        sum += p.getVector3fMap();
      }
      bgr_count += ColorAndOne(p);
    } while (++i < end);
    voxel.sum = sum;
    std::memcpy(voxel.bgr_count, &bgr_count, sizeof(bgr_count));
    first = end;
  }
  if (touched) touched->resize(n_reported);
}

Eigen::Vector3f VoxelMap::Position(uint32_t index) const {
  return voxels_[index].sum / static_cast<float>(voxels_[index].bgr_count[3]);
}

pcl::PointXYZRGB VoxelMap::Point(uint32_t index) const {
  const Eigen::Vector3f pos = Position(index);
  const uint32_t* bgr_count = voxels_[index].bgr_count;
  const Eigen::Vector3f rgb = Eigen::Vector3f(static_cast<float>(bgr_count[2]), static_cast<float>(bgr_count[1]),
                                              static_cast<float>(bgr_count[0])) /
                              static_cast<float>(bgr_count[3]);
  pcl::PointXYZRGB p;
  p.x = pos.x(), p.y = pos.y(), p.z = pos.z();
  p.r = static_cast<uint8_t>(std::lround(rgb.x()));
  p.g = static_cast<uint8_t>(std::lround(rgb.y()));
  p.b = static_cast<uint8_t>(std::lround(rgb.z()));
  p.a = 255;
  return p;
}

size_t VoxelMap::MemoryBytes() const {
  return slots_key_.size() * (sizeof(uint64_t) + sizeof(uint32_t)) + block_voxels_.capacity() * sizeof(int32_t) +
         voxels_.capacity() * sizeof(Voxel) + 2 * range_lo_.capacity() * sizeof(VoxelKey);
}

ColorCloud VoxelMap::ToCloud() const {
  ColorCloud cloud;
  cloud.reserve(size());
  for (uint32_t i = 0; i < size(); ++i) cloud.push_back(Point(i));
  return cloud;
}

}  // namespace semap
