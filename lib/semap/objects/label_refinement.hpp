// Label refinement by geometric segments: a labeling that spreads labels
// point by point (the posts' influence spheres) crosses object borders onto
// floors, walls and neighbours. Here the map without its dominant planes is
// split into connected segments, and each segment is labeled by the votes
// of its voxels: a segment whose best label holds min_share of it and all
// but min_share of its labeled voxels takes that label whole (its unlabeled
// parts and the spill of other labels onto it included, but not a second
// label with posts of its own there: RefineConfig::keep_posts); in the others (no
// label, or several objects joined) each voxel keeps its own label. Voxels
// on dominant walls keep their label only near a support point (a post) of
// that label on the same plane: a door is a plane in a wall, and its posts
// lie on it; voxels on the floor and the ceiling keep none (RefineConfig).
#pragma once

#include <string>
#include <vector>

#include "semap/mapping/label_clouds.hpp"
#include "semap/mapping/labeling_method.hpp"
#include "semap/objects/dominant_planes.hpp"
#include "semap/objects/voxel_components.hpp"

namespace semap {

enum class RefineMode { kSegments, kNone };

/// "segments" or "none"; throws UsageError("--refine") otherwise.
RefineMode ParseRefineMode(const std::string& text);
const char* ToString(RefineMode mode);

struct RefineConfig {
  /// (--refine) segments by default, as measured by scripts/bench_objects.sh
  /// (posts, ground-truth poses, mean IoU none -> segments): office walk
  /// 0.647 -> 0.754, kitchen walk 0.611 -> 0.760, open-office walk 0.678 ->
  /// 0.754, classroom walk (held out) 0.656 -> 0.706.
  RefineMode mode = RefineMode::kSegments;
  double min_share = 0.2;         ///< see the top [-] (--segment-share)
  double plane_support_m = 0.1;   ///< a plane voxel keeps its label within this of a same-label post [m] (--plane-support)
  /// A segment is not taken whole when a second label has at least 3 posts
  /// in it and this share of the best label's (an object on another: a
  /// microwave on its table); its voxels keep their own labels. 0 = off, as
  /// the paper's vote [-] (--segment-post-share)
  double post_share = 0.0;
  /// In a segment taken whole, the voxels of a second label with at least
  /// this many posts in the segment keep that label (a monitor on a desk,
  /// a microwave on a counter: objects of their own, not spill); 0 = off.
  /// 50 chosen from 10, 20, 50, 100, 200 on eleven rooms of
  /// scripts/bench_instances.sh, mean IoU 0.737 -> 0.741 there and 0.713 ->
  /// 0.731 on the five others [posts] (--segment-keep-posts)
  int keep_posts = 50;
  /// Voxels on horizontal dominant planes (the floor, the ceiling: normal
  /// within 30 deg of vertical) keep no label even near posts: a box around
  /// a standing object always holds floor, and its posts there are spill;
  /// true keeps them like a wall's (a rug, a mat).
  bool labels_on_floor = false;
};

/// Throws UsageError naming the flag.
void Validate(const RefineConfig& config);

struct RefineReport {
  size_t segments = 0;          ///< geometric segments
  size_t voxels_before = 0;     ///< labeled voxels before
  size_t voxels_after = 0;      ///< ... and after
  size_t plane_voxels_kept = 0; ///< plane voxels that kept their label (near a post)
  size_t floor_voxels_cleared = 0;  ///< labeled voxels at or below the floor's level (NearFloor) that lost it
};

/// The refined clouds (one per label of `clouds`). A voxel's own label is
/// the first of its labels (the posts' clouds hold one per voxel).
/// `segments` are the components of the voxels off the planes.
LabelClouds RefineBySegments(const VoxelMap& map, const LabelClouds& clouds, const DominantPlanes& planes,
                             const VoxelComponents& segments, const std::vector<SupportPoint>& support,
                             const RefineConfig& config, RefineReport* report = nullptr);

}  // namespace semap
