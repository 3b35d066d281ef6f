#include "semap/mapping/influence.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <thread>

#include "semap/base/parallel_for.hpp"
#include "semap/mapping/post_kdtree.hpp"

namespace semap {
namespace {

// Labels points order[begin, end) (sorted by cell) against the index. For
// each run of points in one cell, the posts within radius of that cell's box
// are gathered once (grouped by label); each point then scans them.
void LabelRange(const PostIndex& index, const std::vector<Eigen::Vector3f>& sorted_points,
                const std::vector<uint32_t>& order, size_t begin, size_t end, int64_t reach,
                const InfluenceConfig& config, Labeling& out) {
  const float r2 = static_cast<float>(config.radius_m * config.radius_m);
  GatheredPosts near;
  std::vector<float> d2;
  std::vector<LabeledDistance> nb;
  PostIndex::Cell run_cell(INT64_MIN, 0, 0);
  for (size_t o = begin; o < end; ++o) {
    const Eigen::Vector3f& p = sorted_points[o];
    const PostIndex::Cell c = index.CellOf(p);
    if (c != run_cell) {
      run_cell = c;
      index.GatherNearCell(c, reach, config.radius_m, &near);
      d2.resize(near.x.size());
      nb.resize(near.x.size());
    }
    const size_t m = near.x.size();
    const float px = p.x(), py = p.y(), pz = p.z();
    const float* __restrict xs = near.x.data();
    const float* __restrict ys = near.y.data();
    const float* __restrict zs = near.z.data();
    float* __restrict ds = d2.data();
    for (size_t j = 0; j < m; ++j) {  // vectorized
      const float ex = xs[j] - px, ey = ys[j] - py, ez = zs[j] - pz;
      ds[j] = ex * ex + ey * ey + ez * ez;
    }
    int found = 0;
    for (size_t j = 0; j < m; ++j) {  // branch-free compaction
      nb[found] = {near.label[j], ds[j], near.weight[j]};
      found += ds[j] <= r2;
    }
    const uint32_t i = order[o];
    StrongestLabelOfGrouped(nb.data(), found, config, &out.labels[i], &out.influence[i]);
  }
}

}  // namespace

Labeling LabelPoints(const std::vector<Eigen::Vector3f>& points_W, const PostIndex& index,
                     const InfluenceConfig& config) {
  Validate(config);
  const size_t n = points_W.size();
  Labeling out = Labeling::Unlabeled(n);
  if (n == 0 || index.empty()) return out;
  // Sort the points by cell so that neighbouring cells are gathered once per
  // run of points in the same cell.
  const int64_t reach = static_cast<int64_t>(std::ceil(config.radius_m / index.cell_m() - 1e-9));
  std::vector<Eigen::Vector3f> sorted;
  const std::vector<uint32_t> order = index.SortByCell(points_W, reach, config.threads, &sorted);
  // Split at run boundaries into one chunk per thread.
  const int threads = std::max(1, std::min<int>(config.threads, static_cast<int>(order.size() / 4096) + 1));
  std::vector<size_t> bounds{0};
  for (int t = 1; t < threads; ++t) {
    size_t b = std::max(bounds.back(), order.size() * t / threads);
    while (b > 0 && b < order.size() && index.CellOf(sorted[b]) == index.CellOf(sorted[b - 1])) ++b;
    bounds.push_back(b);
  }
  bounds.push_back(order.size());
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) {
    workers.emplace_back([&, t] { LabelRange(index, sorted, order, bounds[t], bounds[t + 1], reach, config, out); });
  }
  LabelRange(index, sorted, order, bounds[0], bounds[1], reach, config, out);
  for (auto& w : workers) w.join();
  for (int32_t l : out.labels) out.labeled += l >= 0;
  return out;
}

Labeling LabelPoints(const std::vector<Eigen::Vector3f>& points_W, const InfluencePosts& posts,
                     const InfluenceConfig& config) {
  Validate(config);
  if (config.index == PostIndexKind::kKdTree) return LabelPoints(points_W, PostKdTree(posts), config);
  return LabelPoints(points_W, PostIndex(posts, config.radius_m), config);
}

Labeling LabelVoxels(const VoxelMap& map, uint32_t min_samples, const InfluencePosts& posts,
                     const InfluenceConfig& config, size_t* few_samples) {
  Validate(config);
  const bool cells = config.index == PostIndexKind::kCells;
  std::optional<PostIndex> index;
  std::optional<PostKdTree> tree;
  int64_t reach = 0;
  std::vector<uint8_t> near;
  if (cells) {
    index.emplace(posts, config.radius_m);
    reach = static_cast<int64_t>(std::ceil(config.radius_m / index->cell_m() - 1e-9));
    near = index->CellsNearPosts(reach);
  } else {
    tree.emplace(posts);
  }
  // The voxels to search and their positions, in voxel order: each thread
  // collects a contiguous part.
  const int parts = std::max(1, config.threads);
  std::vector<std::vector<uint32_t>> part_voxels(parts);
  std::vector<std::vector<Eigen::Vector3f>> part_points(parts);
  std::vector<size_t> part_few(parts, 0);
  ParallelFor(parts, map.size(), [&](int t, size_t b, size_t e) {
    for (size_t v = b; v < e; ++v) {
      if (map.Count(static_cast<uint32_t>(v)) < min_samples) {
        ++part_few[t];
        continue;
      }
      const Eigen::Vector3f p = map.Position(static_cast<uint32_t>(v));
      if (cells && !index->NearPosts(p, reach, near)) continue;
      part_voxels[t].push_back(static_cast<uint32_t>(v));
      part_points[t].push_back(p);
    }
  });
  std::vector<uint32_t> voxels;
  std::vector<Eigen::Vector3f> points;
  *few_samples = 0;
  for (int t = 0; t < parts; ++t) {
    voxels.insert(voxels.end(), part_voxels[t].begin(), part_voxels[t].end());
    points.insert(points.end(), part_points[t].begin(), part_points[t].end());
    *few_samples += part_few[t];
  }
  const Labeling found = cells ? LabelPoints(points, *index, config) : LabelPoints(points, *tree, config);
  Labeling out = Labeling::Unlabeled(map.size());
  for (size_t i = 0; i < voxels.size(); ++i) {
    out.labels[voxels[i]] = found.labels[i];
    out.influence[voxels[i]] = found.influence[i];
  }
  out.labeled = found.labeled;
  return out;
}

Labeling LabelPointsBruteForce(const std::vector<Eigen::Vector3f>& points_W, const InfluencePosts& posts,
                               const InfluenceConfig& config) {
  Validate(config);
  const size_t n = points_W.size();
  Labeling out = Labeling::Unlabeled(n);
  const double r2 = config.radius_m * config.radius_m;
  std::vector<LabeledDistance> nb;
  for (size_t i = 0; i < n; ++i) {
    nb.clear();
    for (size_t j = 0; j < posts.positions_W.size(); ++j) {
      const Eigen::Vector3f& q = posts.positions_W[j];
      if (!q.allFinite()) continue;
      const float d2 = (q - points_W[i]).squaredNorm();
      if (d2 <= r2) nb.push_back({posts.labels[j], d2, posts.weights.empty() ? 1.0f : posts.weights[j]});
    }
    StrongestLabel(nb.data(), static_cast<int>(nb.size()), config, &out.labels[i], &out.influence[i]);
    out.labeled += out.labels[i] >= 0;
  }
  return out;
}

}  // namespace semap
