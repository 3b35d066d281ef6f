// Labeling of points by the influence of nearby posts (Sec. IV-C of "An
// Efficient Probability-Based Method of Fusing Mapping Data with Neural Network
// Object Detection Labels"): every point takes the label of strongest
// influence (influence_formula.hpp) among the posts within D, searched with a
// cell list (post_index.hpp, the default) or a kd-tree (post_kdtree.hpp).
// Both give identical labels. Distances are in metres, all in frame W.
//
// Why a full labeling pass instead of an incremental cache (Sec. IV-F): the
// PostIndex is built in O(N) with a radix sort and a full pass labels millions
// of points per second on two cores (see tests/bench/bench_influence.cpp), so
// relabeling the whole map once at the end costs less than bookkeeping which
// neighbourhoods changed after every frame. LabelVoxels searches only the
// voxels near a non-empty cell of the index.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "semap/mapping/influence_formula.hpp"
#include "semap/mapping/post_index.hpp"
#include "semap/mapping/voxel_map.hpp"

namespace semap {

struct Labeling {
  std::vector<int32_t> labels;   ///< per point, -1 = unlabeled
  std::vector<float> influence;  ///< influence of the chosen (or best) label, 0 if none
  size_t labeled = 0;            ///< points with a label

  /// `points` points, none labeled.
  static Labeling Unlabeled(size_t points) {
    return {std::vector<int32_t>(points, -1), std::vector<float>(points, 0.0f), 0};
  }
};

/// Labels every point with the label of strongest influence if it reaches
/// config.min_influence (ties: smaller label). Uses config.threads threads.
/// config.radius_m must not exceed index.cell_m().
Labeling LabelPoints(const std::vector<Eigen::Vector3f>& points_W, const PostIndex& index,
                     const InfluenceConfig& config);

/// The same through the index config.index names, built over `posts`: a
/// PostIndex of cell D (cells) or a PostKdTree (kdtree).
Labeling LabelPoints(const std::vector<Eigen::Vector3f>& points_W, const InfluencePosts& posts,
                     const InfluenceConfig& config);

/// LabelPoints over the voxels of `map` at their mean positions, through the
/// index config.index names: labels[v] is voxel v's, -1 (influence 0) for
/// the voxels of fewer than `min_samples` depth samples, which
/// `few_samples` counts. With the cell list, only the voxels whose cell has
/// a non-empty cell within reach are searched (the others have no post
/// within D), so the cost follows the posts' surroundings, not the map.
Labeling LabelVoxels(const VoxelMap& map, uint32_t min_samples, const InfluencePosts& posts,
                     const InfluenceConfig& config, size_t* few_samples);

/// Same result by testing every post (O(points x posts); for benchmarks).
Labeling LabelPointsBruteForce(const std::vector<Eigen::Vector3f>& points_W, const InfluencePosts& posts,
                               const InfluenceConfig& config);

}  // namespace semap
