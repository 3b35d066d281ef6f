#include "semap/synth/synth_ground_truth.hpp"

#include <cmath>

#include "semap/base/error.hpp"

namespace semap {

GroundTruthSurface::GroundTruthSurface(double voxel_m) : voxel_m_(voxel_m), blocks_(1 << 14) {
  if (!(voxel_m > 0.0)) throw UsageError("--gt-voxel", "must be positive");
}

bool GroundTruthSurface::Insert(uint64_t key) {
  // Blocks of 4x4x4 voxels share one hash entry with a 64-bit occupancy mask:
  // neighbouring pixels fall into the same few blocks, which stay in cache.
  const uint64_t i = key >> 42 & 0x1FFFFF, j = key >> 21 & 0x1FFFFF, k = key & 0x1FFFFF;
  const uint64_t block_key = 1ull << 63 | (i >> 2) << 38 | (j >> 2) << 19 | (k >> 2);
  const uint64_t bit = 1ull << ((i & 3) | (j & 3) << 2 | (k & 3) << 4);
  if (2 * (used_ + 1) > blocks_.size()) {
    std::vector<Block> old(blocks_.size() * 2);
    old.swap(blocks_);
    used_ = 0;
    for (const Block& b : old) {
      if (b.key != 0) *FindOrAddBlock(b.key) = b;
    }
  }
  Block* block = FindOrAddBlock(block_key);
  if (block->mask & bit) return false;
  block->mask |= bit;
  return true;
}

GroundTruthSurface::Block* GroundTruthSurface::FindOrAddBlock(uint64_t block_key) {
  const size_t mask = blocks_.size() - 1;
  uint64_t h = block_key ^ (block_key >> 33);  // mix all three axes into the low bits
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  for (size_t slot = h & mask;; slot = (slot + 1) & mask) {
    Block& b = blocks_[slot];
    if (b.key == block_key) return &b;
    if (b.key == 0) {
      b.key = block_key;
      ++used_;
      return &b;
    }
  }
}

void GroundTruthSurface::Add(const RenderedView& view, const cv::Mat& labels, const cv::Mat& objects,
                             const cv::Mat& sensor_depth, const Intrinsics& k, const Eigen::Isometry3d& T_W_C) {
  const Eigen::Matrix3f R = T_W_C.linear().cast<float>();
  const Eigen::Vector3f t = T_W_C.translation().cast<float>();
  const double inv = 1.0 / voxel_m_;
  row_keys_.assign(view.depth_m.cols, 0);
  for (int v = 0; v < view.depth_m.rows; ++v) {
    const float* z_row = view.depth_m.ptr<float>(v);
    const uint16_t* d_row = sensor_depth.ptr<uint16_t>(v);
    const int* l_row = labels.ptr<int>(v);
    const int* o_row = objects.ptr<int>(v);
    uint64_t previous_key = 0;  // neighbouring pixels often share a voxel
    uint64_t* above = row_keys_.data();
    for (int u = 0; u < view.depth_m.cols; ++u) {
      if (d_row[u] == 0) continue;
      const float z = z_row[u];
      const Eigen::Vector3f p_C(static_cast<float>((u - k.cx) / k.fx) * z,
                                static_cast<float>((v - k.cy) / k.fy) * z, z);
      const Eigen::Vector3f p_W = R * p_C + t;
      // 21 bits per axis, offset so that the packed key is never 0.
      uint64_t key = 0;
      for (int i = 0; i < 3; ++i) {
        const int64_t cell = static_cast<int64_t>(std::floor(p_W[i] * inv)) + (1 << 20);
        key = key << 21 | (static_cast<uint64_t>(cell) & 0x1FFFFF);
      }
      key |= 1ull << 63;
      // Keys remembered here are in the set already, so skipping them is exact.
      const bool repeat = key == previous_key || key == above[u];
      previous_key = key;
      above[u] = key;
      if (repeat) continue;
      if (!Insert(key)) continue;
      pcl::PointXYZL p;
      p.x = p_W.x(), p.y = p_W.y(), p.z = p_W.z();
      p.label = static_cast<uint32_t>(l_row[u]);
      cloud_.push_back(p);
      objects_.push_back(o_row[u]);
    }
  }
}

GroundTruthObjects ObservedObjects(const SynthScene& scene, const GroundTruthSurface& surface) {
  const size_t n = scene.objects.size();
  std::vector<Eigen::Vector3d> sum(n, Eigen::Vector3d::Zero());
  std::vector<Eigen::AlignedBox3d> box(n);
  std::vector<size_t> count(n, 0);
  const auto& cloud = surface.cloud();
  for (size_t i = 0; i < cloud.size(); ++i) {
    const int o = surface.objects()[i];
    if (o < 0 || o >= static_cast<int>(n)) continue;
    const Eigen::Vector3d p = cloud[i].getVector3fMap().cast<double>();
    sum[o] += p;
    box[o].extend(p);
    ++count[o];
  }
  GroundTruthObjects out;
  out.voxel_m = surface.voxel_m();
  for (size_t o = 0; o < n; ++o) {
    if (count[o] == 0) continue;
    GroundTruthObject g;
    g.id = static_cast<int>(o) + 1;
    g.label = scene.classes[scene.objects[o].label];
    g.name = scene.objects[o].name;
    g.centroid_W = sum[o] / static_cast<double>(count[o]);
    g.aabb_min_W = box[o].min();
    g.aabb_max_W = box[o].max();
    g.voxels = count[o];
    out.objects.push_back(g);
  }
  return out;
}

}  // namespace semap
