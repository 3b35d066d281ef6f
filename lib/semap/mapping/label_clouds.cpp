#include "semap/mapping/label_clouds.hpp"

#include <algorithm>

namespace semap {

CropRegion RegionOf(const Eigen::AlignedBox3f& box_F, const Eigen::Isometry3f& T_W_F) {
  CropRegion region;
  region.T_F_W = T_W_F.inverse();
  region.min = box_F.min();  // an empty box has min > max: Crop() removes nothing
  region.max = box_F.max();
  return region;
}

CropRegion BoundingRegion(const ColorCloud& points_F, const Eigen::Isometry3f& T_W_F) {
  Eigen::AlignedBox3f box;
  for (const auto& p : points_F.points) box.extend(p.getVector3fMap());
  return RegionOf(box, T_W_F);
}

LabelClouds::LabelClouds(int num_labels)
    : num_labels_(num_labels), words_((num_labels + 63) / 64), counts_(static_cast<size_t>(num_labels), 0) {}

void LabelClouds::Grow(size_t voxels) {
  if (bits_.size() < voxels * words_) bits_.resize(voxels * words_, 0);
}

void LabelClouds::Add(int label, const std::vector<uint32_t>& voxels, const VoxelMap& map) {
  Grow(map.size());
  const int word = label / 64;
  const uint64_t bit = uint64_t{1} << (label % 64);
  size_t added = 0;
  for (uint32_t v : voxels) {
    uint64_t& w = bits_[static_cast<size_t>(v) * words_ + word];
    added += (w & bit) == 0;
    w |= bit;
  }
  counts_[label] += added;
}

size_t LabelClouds::Crop(const std::vector<int>& labels, const CropRegion& region, const VoxelMap& map,
                         CropReport* report) {
  Grow(map.size());
  std::vector<uint64_t> mask(static_cast<size_t>(words_), 0);
  bool any = false;
  for (int l : labels) {
    if (counts_[l] == 0) continue;
    mask[l / 64] |= uint64_t{1} << (l % 64);
    any = true;
  }
  CropReport r;
  if (!any || !(region.min.array() <= region.max.array()).all()) {
    if (report) *report = r;
    return 0;
  }
  const Eigen::Matrix3f abs_R = region.T_F_W.linear().cwiseAbs();
  const float voxel = static_cast<float>(map.voxel_m());
  size_t removed = 0;
  for (size_t run = 0; run < map.ranges(); ++run) {
    // The run's key box in the world, seen from the region's frame F: its
    // centre and the half extents of its rotated box, widened by a margin
    // for rounding (a wider box only sends more voxels to the exact test).
    const Eigen::Vector3f lo_W = map.range_lo(run).cast<float>() * voxel;
    const Eigen::Vector3f hi_W = (map.range_hi(run) + VoxelKey::Ones()).cast<float>() * voxel;
    const float margin = 1e-3f + 1e-5f * std::max(lo_W.cwiseAbs().maxCoeff(), hi_W.cwiseAbs().maxCoeff());
    const Eigen::Vector3f centre_F = region.T_F_W * (0.5f * (lo_W + hi_W));
    const Eigen::Vector3f half_F = abs_R * (0.5f * (hi_W - lo_W) + Eigen::Vector3f::Constant(margin));
    if (((centre_F + half_F).array() < region.min.array()).any() ||
        ((centre_F - half_F).array() > region.max.array()).any()) {
      ++r.runs_skipped;
      continue;
    }
    const bool whole = ((centre_F - half_F).array() >= region.min.array()).all() &&
                       ((centre_F + half_F).array() <= region.max.array()).all();
    r.runs_whole += whole;
    const uint32_t begin = static_cast<uint32_t>(run << VoxelMap::kRangeBits);
    const uint32_t end = static_cast<uint32_t>(std::min(map.size(), (run + 1) << VoxelMap::kRangeBits));
    for (uint32_t v = begin; v < end; ++v) {
      uint64_t* w = &bits_[static_cast<size_t>(v) * words_];
      bool member = false;
      for (int i = 0; i < words_; ++i) member |= (w[i] & mask[i]) != 0;
      if (!member) continue;
      if (!whole) {
        ++r.voxels_checked;
        const Eigen::Vector3f p_F = region.T_F_W * map.Position(v);
        if (!((p_F.array() >= region.min.array()).all() && (p_F.array() <= region.max.array()).all())) continue;
      }
      for (int i = 0; i < words_; ++i) {
        uint64_t hit = w[i] & mask[i];
        w[i] &= ~mask[i];
        while (hit) {
          const int l = i * 64 + __builtin_ctzll(hit);
          --counts_[l];
          ++removed;
          hit &= hit - 1;
        }
      }
    }
  }
  if (report) *report = r;
  return removed;
}

bool LabelClouds::Contains(uint32_t voxel, int label) const {
  const size_t i = static_cast<size_t>(voxel) * words_ + label / 64;
  return i < bits_.size() && (bits_[i] >> (label % 64)) & 1;
}

std::vector<std::vector<uint32_t>> LabelClouds::Members() const {
  std::vector<std::vector<uint32_t>> members(num_labels_);
  for (int l = 0; l < num_labels_; ++l) members[l].reserve(counts_[l]);
  if (words_ == 0) return members;
  const size_t voxels = bits_.size() / words_;
  for (size_t v = 0; v < voxels; ++v) {
    for (int w = 0; w < words_; ++w) {
      for (uint64_t bits = bits_[v * words_ + w]; bits != 0; bits &= bits - 1) {
        members[w * 64 + __builtin_ctzll(bits)].push_back(static_cast<uint32_t>(v));
      }
    }
  }
  return members;
}

ColorCloud LabelClouds::Extract(int label, const VoxelMap& map) const {
  ColorCloud cloud;
  cloud.reserve(counts_[label]);
  const size_t voxels = std::min(map.size(), bits_.size() / std::max(words_, 1));
  for (uint32_t v = 0; v < voxels; ++v) {
    if (Contains(v, label)) cloud.push_back(map.Point(v));
  }
  return cloud;
}

}  // namespace semap
