#include "semap/mapping/post_kdtree.hpp"

#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "semap/base/parallel_for.hpp"

namespace semap {

struct PostKdTree::Tree {
  pcl::KdTreeFLANN<pcl::PointXYZ> flann;
};

PostKdTree::PostKdTree(const InfluencePosts& posts) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (size_t i = 0; i < posts.positions_W.size(); ++i) {
    const Eigen::Vector3f& p = posts.positions_W[i];
    if (!p.allFinite()) continue;
    cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    positions_W_.push_back(p);
    label_.push_back(posts.labels[i]);
    weight_.push_back(posts.weights.empty() ? 1.0f : posts.weights[i]);
    original_.push_back(static_cast<uint32_t>(i));
  }
  if (cloud->empty()) return;  // KdTreeFLANN prints on an empty cloud
  tree_ = std::make_unique<Tree>();
  tree_->flann.setSortedResults(false);
  tree_->flann.setInputCloud(cloud);
}

PostKdTree::~PostKdTree() = default;
PostKdTree::PostKdTree(PostKdTree&&) noexcept = default;
PostKdTree& PostKdTree::operator=(PostKdTree&&) noexcept = default;

namespace {

/// Candidates of a radius search: KdTreeFLANN::radiusSearch takes the plain
/// radius [m] and returns SQUARED distances [m^2], and FLANN keeps only
/// distances strictly below the radius. The search runs with a radius grown
/// by 1e-4 relative; callers then keep d^2 <= radius^2 computed as the cell
/// list computes it, so both indexes agree on the boundary.
void Candidates(const pcl::KdTreeFLANN<pcl::PointXYZ>& flann, const Eigen::Vector3f& x_W, double radius_m,
                pcl::Indices& ids, std::vector<float>& sq_dists_m2) {
  flann.radiusSearch(pcl::PointXYZ(x_W.x(), x_W.y(), x_W.z()), radius_m * (1.0 + 1e-4), ids, sq_dists_m2);
}

inline float SquaredDistance(const Eigen::Vector3f& post, float px, float py, float pz) {
  const float ex = post.x() - px, ey = post.y() - py, ez = post.z() - pz;
  return ex * ex + ey * ey + ez * ez;
}

}  // namespace

std::vector<uint32_t> PostKdTree::RadiusSearch(const Eigen::Vector3f& x_W, double radius_m) const {
  std::vector<uint32_t> result;
  if (!tree_ || !x_W.allFinite()) return result;
  pcl::Indices ids;
  std::vector<float> sq_dists_m2;
  Candidates(tree_->flann, x_W, radius_m, ids, sq_dists_m2);
  const float r2 = static_cast<float>(radius_m * radius_m);
  for (const int id : ids) {
    if (SquaredDistance(positions_W_[id], x_W.x(), x_W.y(), x_W.z()) <= r2) result.push_back(original_[id]);
  }
  std::sort(result.begin(), result.end());
  return result;
}

Labeling LabelPoints(const std::vector<Eigen::Vector3f>& points_W, const PostKdTree& tree,
                     const InfluenceConfig& config) {
  Validate(config);
  const size_t n = points_W.size();
  Labeling out = Labeling::Unlabeled(n);
  if (n == 0 || tree.empty()) return out;
  // The cell list sums a label's posts in the order (cell z, y, x of cells of
  // edge D, build index): rank the posts that way so the sums, and so the
  // labels and ties, come out the same.
  const size_t m = tree.size();
  const float inv_cell = static_cast<float>(1.0 / config.radius_m);
  std::vector<Eigen::Matrix<int64_t, 3, 1>> cell(m);
  for (size_t j = 0; j < m; ++j) {
    const Eigen::Vector3f& p = tree.positions_W_[j];
    cell[j] = {static_cast<int64_t>(std::floor(p.x() * inv_cell)), static_cast<int64_t>(std::floor(p.y() * inv_cell)),
               static_cast<int64_t>(std::floor(p.z() * inv_cell))};
  }
  std::vector<uint32_t> by_rank(m);
  std::iota(by_rank.begin(), by_rank.end(), 0u);
  std::sort(by_rank.begin(), by_rank.end(), [&](uint32_t a, uint32_t b) {
    if (tree.label_[a] != tree.label_[b]) return tree.label_[a] < tree.label_[b];
    if (cell[a].z() != cell[b].z()) return cell[a].z() < cell[b].z();
    if (cell[a].y() != cell[b].y()) return cell[a].y() < cell[b].y();
    if (cell[a].x() != cell[b].x()) return cell[a].x() < cell[b].x();
    return a < b;  // build order = input order
  });
  std::vector<uint32_t> rank(m);
  for (size_t r = 0; r < m; ++r) rank[by_rank[r]] = static_cast<uint32_t>(r);

  const float r2 = static_cast<float>(config.radius_m * config.radius_m);
  ParallelFor(config.threads, n, [&](int, size_t begin, size_t end) {
    pcl::Indices ids;
    std::vector<float> sq_dists_m2;
    std::vector<uint32_t> kept;
    std::vector<LabeledDistance> nb;
    for (size_t i = begin; i < end; ++i) {
      const Eigen::Vector3f& p = points_W[i];
      if (!p.allFinite()) continue;
      Candidates(tree.tree_->flann, p, config.radius_m, ids, sq_dists_m2);
      kept.clear();
      for (const int id : ids) kept.push_back(rank[id]);
      std::sort(kept.begin(), kept.end());
      nb.clear();
      for (const uint32_t r : kept) {
        const uint32_t j = by_rank[r];
        const float d2 = SquaredDistance(tree.positions_W_[j], p.x(), p.y(), p.z());
        if (d2 <= r2) nb.push_back({tree.label_[j], d2, tree.weight_[j]});
      }
      StrongestLabelOfGrouped(nb.data(), static_cast<int>(nb.size()), config, &out.labels[i], &out.influence[i]);
    }
  });
  for (int32_t l : out.labels) out.labeled += l >= 0;
  return out;
}

}  // namespace semap
