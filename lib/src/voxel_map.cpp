#include "semap/voxel_map.hpp"

#include <cmath>

#include "semap/error.hpp"

namespace semap {

namespace {

constexpr uint64_t kEmpty = ~uint64_t{0};
constexpr int kAxisBits = 21;
constexpr int64_t kAxisOffset = int64_t{1} << (kAxisBits - 1);
constexpr uint64_t kAxisMask = (uint64_t{1} << kAxisBits) - 1;

/// 21 bits per axis: +-2^20 voxels (+-10 km at 1 cm).
uint64_t Pack(const VoxelKey& k) {
  return ((static_cast<uint64_t>(k.x() + kAxisOffset) & kAxisMask) << (2 * kAxisBits)) |
         ((static_cast<uint64_t>(k.y() + kAxisOffset) & kAxisMask) << kAxisBits) |
         (static_cast<uint64_t>(k.z() + kAxisOffset) & kAxisMask);
}

uint64_t Hash(uint64_t key) {
  // splitmix64 finalizer
  key ^= key >> 30;
  key *= 0xbf58476d1ce4e5b9ULL;
  key ^= key >> 27;
  key *= 0x94d049bb133111ebULL;
  key ^= key >> 31;
  return key;
}

}  // namespace

VoxelMap::VoxelMap(double voxel_m) : voxel_m_(voxel_m), inv_voxel_(static_cast<float>(1.0 / voxel_m)) {
  if (!(voxel_m > 0) || !std::isfinite(voxel_m)) throw UsageError("--voxel", "must be a positive size in m");
  slots_key_.assign(1 << 16, kEmpty);
  slots_index_.assign(1 << 16, 0);
}

VoxelKey VoxelMap::KeyOf(const Eigen::Vector3f& p_W) const {
  return VoxelKey(static_cast<int>(std::floor(p_W.x() * inv_voxel_)),
                  static_cast<int>(std::floor(p_W.y() * inv_voxel_)),
                  static_cast<int>(std::floor(p_W.z() * inv_voxel_)));
}

Eigen::Vector3f VoxelMap::CenterOf(const VoxelKey& key) const {
  return (key.cast<float>() + Eigen::Vector3f::Constant(0.5f)) * static_cast<float>(voxel_m_);
}

int64_t VoxelMap::Find(const VoxelKey& key) const {
  const uint64_t packed = Pack(key);
  const size_t mask = slots_key_.size() - 1;
  for (size_t i = Hash(packed) & mask;; i = (i + 1) & mask) {
    if (slots_key_[i] == packed) return slots_index_[i];
    if (slots_key_[i] == kEmpty) return -1;
  }
}

uint32_t VoxelMap::FindOrAdd(const VoxelKey& key) {
  // Keep the load factor under 1/2 so probes stay short.
  if (2 * (count_.size() + 1) > slots_key_.size()) {
    std::vector<uint64_t> old_keys(slots_key_.size() * 2, kEmpty);
    std::vector<uint32_t> old_index(slots_key_.size() * 2, 0);
    old_keys.swap(slots_key_);
    old_index.swap(slots_index_);
    const size_t mask = slots_key_.size() - 1;
    for (size_t s = 0; s < old_keys.size(); ++s) {
      if (old_keys[s] == kEmpty) continue;
      size_t i = Hash(old_keys[s]) & mask;
      while (slots_key_[i] != kEmpty) i = (i + 1) & mask;
      slots_key_[i] = old_keys[s];
      slots_index_[i] = old_index[s];
    }
  }
  const uint64_t packed = Pack(key);
  const size_t mask = slots_key_.size() - 1;
  size_t i = Hash(packed) & mask;
  for (; slots_key_[i] != kEmpty; i = (i + 1) & mask) {
    if (slots_key_[i] == packed) return slots_index_[i];
  }
  const uint32_t index = static_cast<uint32_t>(count_.size());
  slots_key_[i] = packed;
  slots_index_[i] = index;
  keys_.push_back(key);
  sum_.push_back(Eigen::Vector3f::Zero());
  rgb_sum_.push_back(Eigen::Vector3f::Zero());
  count_.push_back(0);
  stamp_.push_back(0);
  return index;
}

void VoxelMap::Insert(const ColorCloud& points_W, std::vector<uint32_t>* touched) {
  if (touched) touched->clear();
  ++insert_stamp_;
  // Neighbouring pixels mostly fall into the same voxel: remember the last
  // one to skip most hash lookups.
  VoxelKey last_key(INT32_MIN, INT32_MIN, INT32_MIN);
  uint32_t last_index = 0;
  for (const auto& p : points_W.points) {
    const Eigen::Vector3f pos(p.x, p.y, p.z);
    const VoxelKey key = KeyOf(pos);
    uint32_t index = last_index;
    if (key != last_key) {
      index = FindOrAdd(key);
      last_key = key;
      last_index = index;
      // A per-voxel stamp marks voxels already reported in this call, so the
      // cost stays proportional to the points inserted, not to the map.
      if (touched && stamp_[index] != insert_stamp_) {
        stamp_[index] = insert_stamp_;
        touched->push_back(index);
      }
    }
    sum_[index] += pos;
    rgb_sum_[index] += Eigen::Vector3f(p.r, p.g, p.b);
    ++count_[index];
  }
}

Eigen::Vector3f VoxelMap::Position(uint32_t index) const { return sum_[index] / static_cast<float>(count_[index]); }

pcl::PointXYZRGB VoxelMap::Point(uint32_t index) const {
  const Eigen::Vector3f pos = Position(index);
  const Eigen::Vector3f rgb = rgb_sum_[index] / static_cast<float>(count_[index]);
  pcl::PointXYZRGB p;
  p.x = pos.x(), p.y = pos.y(), p.z = pos.z();
  p.r = static_cast<uint8_t>(std::lround(rgb.x()));
  p.g = static_cast<uint8_t>(std::lround(rgb.y()));
  p.b = static_cast<uint8_t>(std::lround(rgb.z()));
  p.a = 255;
  return p;
}

ColorCloud VoxelMap::ToCloud() const {
  ColorCloud cloud;
  cloud.reserve(size());
  for (uint32_t i = 0; i < size(); ++i) cloud.push_back(Point(i));
  return cloud;
}

}  // namespace semap
