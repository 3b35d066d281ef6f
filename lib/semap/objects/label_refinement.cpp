#include "semap/objects/label_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "semap/base/cell_key.hpp"
#include "semap/base/error.hpp"
#include "semap/objects/voxel_components.hpp"

namespace semap {

namespace {

// Support points are planar when this share of their cluster (same-label
// points joined through cells of kClusterCellM) lies on the same dominant
// plane [-], [m].
constexpr double kPlanarShare = 0.85;
constexpr double kClusterCellM = 0.25;

// Support points by cell, for "which same-label points are within r".
class SupportGrid {
 public:
  SupportGrid(const std::vector<SupportPoint>& support, double cell_m) : support_(support), cell_m_(cell_m) {
    for (size_t i = 0; i < support.size(); ++i) cells_[PackCell(CellOf(support[i].position_W))].push_back(i);
  }

  /// Calls visit(i) for each support point of `label` within radius_m (<= the cell size) of p.
  template <typename Visit>
  void ForNear(const Eigen::Vector3f& p, int label, float radius_m, Visit&& visit) const {
    const Eigen::Vector3i c = CellOf(p);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(PackCell(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (size_t i : it->second) {
            const SupportPoint& s = support_[i];
            if (s.label == label && (s.position_W - p).squaredNorm() <= radius_m * radius_m) visit(i);
          }
        }
      }
    }
  }

 private:
  Eigen::Vector3i CellOf(const Eigen::Vector3f& p) const {
    return (p.cast<double>() / cell_m_).array().floor().cast<int>();
  }

  const std::vector<SupportPoint>& support_;
  double cell_m_;
  std::unordered_map<uint64_t, std::vector<size_t>> cells_;
};

// The support points of each label in clusters: the points on a grid of
// kClusterCellM cells, the cells of a label joined to their 26 neighbours
// (voxel_components.hpp), so points about one cell apart are one cluster.
// Returns each point's cluster, unique over labels.
std::vector<int> SupportClusters(const std::vector<SupportPoint>& support) {
  VoxelMap cells(kClusterCellM);
  ColorCloud points;
  points.resize(support.size());
  for (size_t i = 0; i < support.size(); ++i) points[i].getVector3fMap() = support[i].position_W;
  cells.Insert(points);
  int labels = 0;
  for (const SupportPoint& p : support) labels = std::max(labels, p.label + 1);
  std::vector<std::vector<uint32_t>> cells_of_label(labels);
  std::vector<uint32_t> cell_of(support.size());
  for (size_t i = 0; i < support.size(); ++i) {
    cell_of[i] = static_cast<uint32_t>(cells.Find(cells.KeyOf(support[i].position_W)));
    if (support[i].label >= 0) cells_of_label[support[i].label].push_back(cell_of[i]);
  }
  // Per label: its cells' components, numbered after the labels before it.
  std::vector<std::unordered_map<uint32_t, int>> cluster_of_cell(labels);
  int first = 0;
  for (int l = 0; l < labels; ++l) {
    std::vector<uint32_t>& list = cells_of_label[l];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    const VoxelComponents components = ConnectedComponents(cells, list, 1);
    for (size_t k = 0; k < list.size(); ++k) cluster_of_cell[l][list[k]] = first + components.component_of[k];
    first += static_cast<int>(components.count());
  }
  std::vector<int> cluster_of(support.size(), -1);
  for (size_t i = 0; i < support.size(); ++i) {
    if (support[i].label >= 0) cluster_of[i] = cluster_of_cell[support[i].label][cell_of[i]];
  }
  return cluster_of;
}

// The dominant plane each support point lies on as part of a planar object
// (-1: none): its voxel is on the plane, and so are at least kPlanarShare of
// the points of its cluster (same label, SupportClusters). A door's posts
// lie in the wall; the posts that a chair's box put on the wall and the floor
// around it are joined to the chair's own posts, most of them off the planes.
std::vector<int> PlanarSupport(const VoxelMap& map, const DominantPlanes& planes,
                               const std::vector<SupportPoint>& support) {
  std::vector<int> plane_of(support.size(), -1);
  for (size_t i = 0; i < support.size(); ++i) {
    const int64_t v = map.Find(map.KeyOf(support[i].position_W));
    if (v >= 0) plane_of[i] = planes.plane_of[v];
  }
  const std::vector<int> cluster_of = SupportClusters(support);
  // Points per (cluster, plane), and per cluster.
  std::unordered_map<uint64_t, int> on_plane;
  std::unordered_map<int, int> in_cluster;
  for (size_t i = 0; i < support.size(); ++i) {
    ++in_cluster[cluster_of[i]];
    if (plane_of[i] >= 0) ++on_plane[(static_cast<uint64_t>(cluster_of[i]) << 32) | static_cast<uint32_t>(plane_of[i])];
  }
  std::vector<int> planar(support.size(), -1);
  for (size_t i = 0; i < support.size(); ++i) {
    if (plane_of[i] < 0) continue;
    const int on = on_plane[(static_cast<uint64_t>(cluster_of[i]) << 32) | static_cast<uint32_t>(plane_of[i])];
    if (on >= kPlanarShare * in_cluster[cluster_of[i]]) planar[i] = plane_of[i];
  }
  return planar;
}

}  // namespace

RefineMode ParseRefineMode(const std::string& text) {
  if (text == "segments") return RefineMode::kSegments;
  if (text == "none") return RefineMode::kNone;
  throw UsageError("--refine", "must be segments or none, not '" + text + "'");
}

const char* ToString(RefineMode mode) { return mode == RefineMode::kSegments ? "segments" : "none"; }

void Validate(const RefineConfig& c) {
  if (!(c.min_share > 0 && c.min_share <= 1)) throw UsageError("--segment-share", "must be in (0, 1]");
  if (!(c.plane_support_m > 0 && c.plane_support_m < 10)) throw UsageError("--plane-support", "must be in (0, 10) m");
  if (!(c.post_share >= 0 && c.post_share <= 1)) throw UsageError("--segment-post-share", "must be in [0, 1]");
  if (c.keep_posts < 0) throw UsageError("--segment-keep-posts", "must be >= 0");
}

LabelClouds RefineBySegments(const VoxelMap& map, const LabelClouds& clouds, const DominantPlanes& planes,
                             const VoxelComponents& segments, const std::vector<SupportPoint>& support,
                             const RefineConfig& config, RefineReport* report) {
  Validate(config);
  if (planes.plane_of.size() != map.size() || segments.component_of.size() != map.size()) {
    throw Error("RefineBySegments: planes or segments do not cover the map");
  }
  const int labels = clouds.num_labels();
  // Each voxel's own label: the first of its labels.
  std::vector<int> own(map.size(), -1);
  const std::vector<std::vector<uint32_t>> members_before = clouds.Members();
  for (int l = labels - 1; l >= 0; --l) {
    for (uint32_t v : members_before[l]) {
      if (v < map.size()) own[v] = l;
    }
  }
  // Votes per segment and label (the last column: unlabeled voxels).
  std::vector<uint32_t> votes(segments.count() * (labels + 1), 0);
  for (uint32_t i = 0; i < map.size(); ++i) {
    const int s = segments.component_of[i];
    if (s >= 0) ++votes[s * (labels + 1) + (own[i] < 0 ? labels : own[i])];
  }
  // Support points (posts) per segment and label: a second object inside a
  // segment (a microwave on its table) has posts of its own; spill has few.
  const bool count_posts = config.post_share > 0 || config.keep_posts > 0;
  std::vector<uint32_t> posts_in(count_posts ? segments.count() * labels : 0, 0);
  if (count_posts) {
    for (const SupportPoint& p : support) {
      if (p.label < 0 || p.label >= labels) continue;
      const int64_t v = map.Find(map.KeyOf(p.position_W));
      if (v < 0) continue;
      const int s = segments.component_of[static_cast<size_t>(v)];
      if (s >= 0) ++posts_in[static_cast<size_t>(s) * labels + p.label];
    }
  }
  // The label a segment takes whole: the only one present in it (-1: none,
  // or several: its voxels keep their own).
  std::vector<int> whole(segments.count(), -1);
  for (size_t s = 0; s < segments.count(); ++s) {
    uint32_t labeled = 0, best = 0;
    for (int l = 0; l < labels; ++l) {
      const uint32_t v = votes[s * (labels + 1) + l];
      labeled += v;
      if (v > best) best = v, whole[s] = l;
    }
    // The best label must hold min_share of the segment and all but
    // min_share of its labeled voxels (the others' spill onto it).
    if (best < config.min_share * segments.sizes[s] || best < (1 - config.min_share) * labeled) whole[s] = -1;
    // Another label with posts of its own in the segment is an object on
    // it or against it, not spill: the segment is not taken whole.
    if (whole[s] >= 0 && config.post_share > 0) {
      const int best_label = whole[s];
      const double own_posts = posts_in[s * labels + best_label];
      for (int l = 0; l < labels; ++l) {
        const uint32_t n = posts_in[s * labels + l];
        if (l != best_label && n >= 3 && n >= config.post_share * own_posts) whole[s] = -1;
      }
    }
  }
  LabelClouds refined(labels);
  std::vector<std::vector<uint32_t>> members(labels);
  const std::vector<int> planar_of = PlanarSupport(map, planes, support);
  // The planar support points alone, in cells of plane_support_m: the plane
  // voxels look only among them.
  std::vector<SupportPoint> planar_support;
  std::vector<int> planar;
  for (size_t i = 0; i < support.size(); ++i) {
    if (planar_of[i] >= 0) planar_support.push_back(support[i]), planar.push_back(planar_of[i]);
  }
  const SupportGrid planar_grid(planar_support, config.plane_support_m);
  std::vector<uint8_t> horizontal(planes.planes.size());
  for (size_t p = 0; p < planes.planes.size(); ++p) horizontal[p] = IsHorizontal(planes.planes[p].coefficients);
  RefineReport r;
  r.segments = segments.count();
  for (uint32_t i = 0; i < map.size(); ++i) {
    if (own[i] >= 0) ++r.voxels_before;
    int label = -1;
    const int s = segments.component_of[i];
    if (s >= 0) {
      label = whole[s] >= 0 ? whole[s] : own[i];
      // A second label with posts of its own in the segment keeps its voxels.
      if (whole[s] >= 0 && own[i] >= 0 && own[i] != whole[s] && config.keep_posts > 0 &&
          posts_in[static_cast<size_t>(s) * labels + own[i]] >= static_cast<uint32_t>(config.keep_posts)) {
        label = own[i];
      }
    } else if (own[i] >= 0 && planes.plane_of[i] >= 0 && (config.labels_on_floor || !horizontal[planes.plane_of[i]])) {
      bool supported = false;
      if (!planar_support.empty()) {
        planar_grid.ForNear(map.Position(i), own[i], static_cast<float>(config.plane_support_m),
                            [&](size_t j) { supported = supported || planar[j] == planes.plane_of[i]; });
      }
      if (supported) {
        label = own[i];
        ++r.plane_voxels_kept;
      }
    }
    // The floor keeps no label outside its dominant pieces either: the
    // floor seen between a desk's legs is a segment of its own, or part of
    // the desk's, and takes the desk's label with it.
    if (label >= 0 && !config.labels_on_floor && NearFloor(planes, map.Position(i))) {
      label = -1;
      ++r.floor_voxels_cleared;
    }
    if (label >= 0) members[label].push_back(i), ++r.voxels_after;
  }
  for (int l = 0; l < labels; ++l) refined.Add(l, members[l], map);
  if (report) *report = r;
  return refined;
}

}  // namespace semap
