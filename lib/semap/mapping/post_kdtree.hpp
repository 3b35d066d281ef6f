// The kd-tree over posts that the paper names for the influence search
// (Sec. IV-C): PCL's KdTreeFLANN behind a value type, the alternative to the
// cell list of post_index.hpp (--post-index kdtree). Labels through it equal
// those through the cell list, ties included. PCL headers stay in the .cpp.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "semap/mapping/influence.hpp"

namespace semap {

class PostKdTree {
 public:
  /// Non-finite positions are dropped.
  explicit PostKdTree(const InfluencePosts& posts);
  ~PostKdTree();
  PostKdTree(PostKdTree&&) noexcept;
  PostKdTree& operator=(PostKdTree&&) noexcept;

  size_t size() const { return original_.size(); }
  bool empty() const { return original_.empty(); }

  /// Indices (into the build input) of posts with ||x - p||^2 <= radius_m^2,
  /// ascending.
  std::vector<uint32_t> RadiusSearch(const Eigen::Vector3f& x_W, double radius_m) const;

 private:
  friend Labeling LabelPoints(const std::vector<Eigen::Vector3f>& points_W, const PostKdTree& tree,
                              const InfluenceConfig& config);
  struct Tree;
  std::unique_ptr<Tree> tree_;  ///< null when empty
  // Posts kept (finite), in build order.
  std::vector<Eigen::Vector3f> positions_W_;
  std::vector<int32_t> label_;
  std::vector<float> weight_;
  std::vector<uint32_t> original_;  ///< index in the build input
};

/// Labels as LabelPoints over a PostIndex of cell config.radius_m does, with
/// the same labels and influences (neighbours summed in the same order).
Labeling LabelPoints(const std::vector<Eigen::Vector3f>& points_W, const PostKdTree& tree,
                     const InfluenceConfig& config);

}  // namespace semap
