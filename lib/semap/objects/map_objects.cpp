#include "semap/objects/map_objects.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <future>
#include <iterator>
#include <numeric>
#include <limits>
#include <sstream>
#include <opencv2/core.hpp>
#include <unordered_map>

#include "semap/base/cell_key.hpp"
#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/objects/box_instances.hpp"
#include "semap/objects/object_geometry.hpp"
#include "semap/objects/voxel_components.hpp"

namespace semap {

namespace {

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The label's voxels as `k` groups by k-means on their positions (OpenCV,
// k-means++ seeding, a fixed seed, 3 attempts).
std::vector<std::vector<uint32_t>> KMeansGroups(const VoxelMap& map, const std::vector<uint32_t>& voxels, int k,
                                                bool horizontal = false) {
  std::vector<std::vector<uint32_t>> groups(k);
  if (static_cast<int>(voxels.size()) < k) return groups;
  const int dims = horizontal ? 2 : 3;
  cv::Mat points(static_cast<int>(voxels.size()), dims, CV_32F);
  for (size_t i = 0; i < voxels.size(); ++i) {
    const Eigen::Vector3f p = map.Position(voxels[i]);
    for (int d = 0; d < dims; ++d) points.at<float>(static_cast<int>(i), d) = p[d];
  }
  cv::Mat assignment, centers;
  cv::theRNG().state = 0x5e3a9;
  cv::kmeans(points, k, assignment, cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4), 3,
             cv::KMEANS_PP_CENTERS, centers);
  for (size_t i = 0; i < voxels.size(); ++i) groups[assignment.at<int>(static_cast<int>(i))].push_back(voxels[i]);
  return groups;
}

// Splits each group g that holds k[g] >= 2 objects by k-means (the posts
// paper, Sec. IV-E: viable once the number of objects is known), on x and y
// alone when `horizontal`; the parts after the first go last.
void SplitGroups(const VoxelMap& map, std::vector<std::vector<uint32_t>>& groups, const std::vector<int>& k,
                 bool horizontal, const ObjectConfig& config, BoxJoinReport& report) {
  for (size_t g = 0; g < k.size(); ++g) {
    if (k[g] < 2 || groups[g].size() < static_cast<size_t>(k[g]) * config.min_points) continue;
    std::vector<std::vector<uint32_t>> parts = KMeansGroups(map, groups[g], k[g], horizontal);
    ++report.split;
    groups[g] = std::move(parts[0]);
    for (int p = 1; p < k[g]; ++p) groups.push_back(std::move(parts[p]));
  }
}

// The objects of a label with support points (the posts paper, Sec. IV-E:
// same-label posts closer than a distance are one object, and the points
// near them belong to it): the posts are joined into clusters by single
// linkage within merge_m, and the connected components of the label's
// voxels that hold posts of one cluster are one object. Returns the object
// of each component; -1 for a component that holds no post (a fragment the
// posts do not vouch for).
std::vector<int> JoinByPosts(const VoxelMap& map, const std::vector<uint32_t>& voxels,
                             const VoxelComponents& components, const std::vector<Eigen::Vector3f>& posts,
                             double merge_m) {
  // Posts by cell of merge_m; union-find over posts within merge_m.
  auto cell_of = [&](const Eigen::Vector3f& p) {
    return Eigen::Vector3i((p.cast<double>() / merge_m).array().floor().cast<int>());
  };
  std::unordered_map<uint64_t, std::vector<int>> cells;
  for (size_t i = 0; i < posts.size(); ++i) cells[PackCell(cell_of(posts[i]))].push_back(static_cast<int>(i));
  // Nodes: posts first, then components.
  const int n_posts = static_cast<int>(posts.size());
  std::vector<int> parent(posts.size() + components.count());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  auto join = [&](int a, int b) {
    a = root(a), b = root(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  const float merge2 = static_cast<float>(merge_m * merge_m);
  for (int i = 0; i < n_posts; ++i) {
    const Eigen::Vector3i c = cell_of(posts[i]);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find(PackCell(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells.end()) continue;
          for (int j : it->second) {
            if (j > i && (posts[i] - posts[j]).squaredNorm() <= merge2) join(i, j);
          }
        }
      }
    }
  }
  // A post joins the component that holds its voxel.
  std::unordered_map<uint32_t, int> component_at;
  component_at.reserve(posts.size());
  for (const Eigen::Vector3f& p : posts) {
    const int64_t v = map.Find(map.KeyOf(p));
    if (v >= 0) component_at.emplace(static_cast<uint32_t>(v), -1);
  }
  for (size_t k = 0; k < voxels.size(); ++k) {
    const auto it = component_at.find(voxels[k]);
    if (it != component_at.end()) it->second = components.component_of[k];
  }
  std::vector<uint8_t> supported(components.count(), 0);
  for (int i = 0; i < n_posts; ++i) {
    const int64_t v = map.Find(map.KeyOf(posts[i]));
    if (v < 0) continue;
    const int c = component_at[static_cast<uint32_t>(v)];
    if (c < 0) continue;
    join(i, n_posts + c);
    supported[c] = 1;
  }
  std::vector<int> object_of(components.count(), -1), number(parent.size(), -1);
  int objects = 0;
  for (size_t c = 0; c < components.count(); ++c) {
    if (!supported[c]) continue;
    const int r = root(n_posts + static_cast<int>(c));
    if (number[r] < 0) number[r] = objects++;
    object_of[c] = number[r];
  }
  return object_of;
}

// Joins the groups stacked one over the other (ObjectConfig::stack_*): each
// group's footprint is its sorted cells on the ground plane, and a pair is
// tested only when their boxes overlap from above (a sweep along x).
void JoinStacked(const VoxelMap& map, std::vector<std::vector<uint32_t>>& groups, const ObjectConfig& config) {
  struct Footprint {
    std::vector<uint64_t> cells;
    Eigen::Vector3f lo, hi;
  };
  std::vector<Footprint> f(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    if (groups[g].empty()) continue;
    f[g].lo = f[g].hi = map.Position(groups[g].front());
    for (uint32_t v : groups[g]) {
      const Eigen::Vector3f p = map.Position(v);
      f[g].lo = f[g].lo.cwiseMin(p), f[g].hi = f[g].hi.cwiseMax(p);
      const auto cx = static_cast<int64_t>(std::floor(p.x() / config.stack_cell_m));
      const auto cy = static_cast<int64_t>(std::floor(p.y() / config.stack_cell_m));
      f[g].cells.push_back((static_cast<uint64_t>(cx + (1 << 30)) << 32) | static_cast<uint32_t>(cy + (1 << 30)));
    }
    std::sort(f[g].cells.begin(), f[g].cells.end());
    f[g].cells.erase(std::unique(f[g].cells.begin(), f[g].cells.end()), f[g].cells.end());
  }
  std::vector<size_t> parent(groups.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  // Sweep along x: the pairs whose x ranges overlap.
  std::vector<size_t> order;
  for (size_t g = 0; g < groups.size(); ++g) {
    if (!groups[g].empty()) order.push_back(g);
  }
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return f[a].lo.x() < f[b].lo.x(); });
  for (size_t i = 0; i < order.size(); ++i) {
    const size_t a = order[i];
    for (size_t j = i + 1; j < order.size() && f[order[j]].lo.x() <= f[a].hi.x(); ++j) {
      const size_t b = order[j];
      if (f[a].lo.y() > f[b].hi.y() || f[b].lo.y() > f[a].hi.y()) continue;
      const float gap = std::max(f[a].lo.z() - f[b].hi.z(), f[b].lo.z() - f[a].hi.z());
      if (gap > config.stack_gap_m) continue;
      std::vector<uint64_t> shared;
      std::set_intersection(f[a].cells.begin(), f[a].cells.end(), f[b].cells.begin(), f[b].cells.end(),
                            std::back_inserter(shared));
      if (shared.size() >= config.stack_overlap * std::min(f[a].cells.size(), f[b].cells.size())) {
        parent[std::max(root(a), root(b))] = std::min(root(a), root(b));
      }
    }
  }
  for (size_t g = 0; g < groups.size(); ++g) {
    const size_t r = root(g);
    if (r == g) continue;
    groups[r].insert(groups[r].end(), groups[g].begin(), groups[g].end());
    groups[g].clear();
  }
}

}  // namespace

void Validate(const ObjectConfig& c) {
  if (c.min_points < 1) throw UsageError("--min-object-points", "must be at least 1");
  if (!(c.min_score >= 0 && c.min_score <= 1)) throw UsageError("--min-object-score", "must be in [0, 1]");
  if (c.cell_voxels < 1 || c.cell_voxels > 100) throw UsageError("object cell voxels", "must be in [1, 100]");
  for (const auto& [label, k] : c.expect) {
    if (k < 1 || k > 10000) throw UsageError("--expect", "count of '" + label + "' must be in [1, 10000]");
  }
  if (!(c.max_view_depth_m > 0)) throw UsageError("object view depth", "must be > 0 m");
  if (!(c.post_merge_m > 0 && c.post_merge_m < 100)) throw UsageError("--object-merge", "must be in (0, 100) m");
  if (!(c.stack_gap_m >= 0 && c.stack_gap_m < 10)) throw UsageError("object stack gap", "must be in [0, 10) m");
  if (!(c.stack_overlap > 0 && c.stack_overlap <= 1)) throw UsageError("object stack overlap", "must be in (0, 1]");
  if (!(c.stack_cell_m > 0.001 && c.stack_cell_m < 10)) throw UsageError("object stack cell", "must be in (0.001, 10) m");
  if (!(c.box_share >= 0 && c.box_share <= 1)) throw UsageError("--object-box-share", "must be in [0, 1]");
  if (c.box_min_ends < 1) throw UsageError("object box min ends", "must be at least 1");
  if (!(c.split_m >= 0 && c.split_m < 100)) throw UsageError("--object-split", "must be in [0, 100) m");
  if (c.threads < 1 || c.threads > 256) throw UsageError("--threads", "must be in [1, 256]");
  if (!(c.look_alike_share >= 0 && c.look_alike_share <= 1)) {
    throw UsageError("--object-look-alike", "must be in [0, 1]");
  }
}

std::map<std::string, int> ParseExpect(const std::string& text) {
  std::map<std::string, int> expect;
  if (Trim(text).empty()) return expect;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    const size_t eq = item.rfind('=');
    const std::string label = Trim(eq == std::string::npos ? item : item.substr(0, eq));
    const std::string count = eq == std::string::npos ? "" : Trim(item.substr(eq + 1));
    int k = 0;
    size_t used = 0;
    try {
      k = std::stoi(count, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (label.empty() || count.empty() || used != count.size() || k < 1) {
      throw UsageError("--expect", "'" + item + "' is not LABEL=COUNT with COUNT >= 1 (e.g. chair=4,desk=3)");
    }
    if (!expect.emplace(label, k).second) throw UsageError("--expect", "'" + label + "' is given twice");
  }
  return expect;
}

namespace {

/// The objects of label `l` (its member voxels), ids not yet set: k-means
/// when `expected` > 0, else components joined by posts, stacking and boxes.
std::vector<MapObject> LabelObjects(const VoxelMap& map, const std::vector<uint32_t>& voxels, int l,
                                    const std::vector<Eigen::Vector3f>& support, int expected,
                                    const ObjectConfig& config, const DetectionFootprints* footprints,
                                    BoxJoinReport& boxes) {
  std::vector<MapObject> objects;
  if (voxels.empty()) return objects;
  std::vector<std::vector<uint32_t>> groups;
  if (expected > 0) {
    groups = KMeansGroups(map, voxels, expected);
  } else {
    const VoxelComponents components = ConnectedComponents(map, voxels, config.cell_voxels);
    const std::vector<int> group_of = support.empty() ? std::vector<int>(components.count())
                                                      : JoinByPosts(map, voxels, components, support,
                                                                    config.post_merge_m);
    const int count = group_of.empty() ? 0 : *std::max_element(group_of.begin(), group_of.end()) + 1;
    groups.assign(support.empty() ? components.count() : count, {});
    std::vector<int> piece_of(voxels.size());
    for (size_t k = 0; k < voxels.size(); ++k) {
      const int c = components.component_of[k];
      piece_of[k] = support.empty() ? c : group_of[c];
      if (piece_of[k] >= 0) groups[piece_of[k]].push_back(voxels[k]);
    }
    const bool by_boxes = footprints && config.box_share > 0, split = by_boxes && config.split_m > 0;
    const std::vector<std::vector<int>> apart =
        split ? PiecesApartByBoxes(map, groups, *footprints, static_cast<uint16_t>(l), config)
              : std::vector<std::vector<int>>{};
    JoinStacked(map, groups, config);
    if (by_boxes) JoinByBoxes(map, groups, *footprints, static_cast<uint16_t>(l), config, boxes);
    if (split) {
      // Pieces apart that the stacking joined (two chairs over their bases), side by side.
      SplitGroups(map, groups, ObjectsPerGroupByApartPieces(voxels, piece_of, apart, groups), true, config, boxes);
      SplitGroups(map, groups, ObjectsPerGroupByBoxes(map, groups, *footprints, static_cast<uint16_t>(l), config),
                  false, config, boxes);
    }
  }
  for (auto& g : groups) {
    if (static_cast<int>(g.size()) < config.min_points) continue;
    MapObject o;
    o.label = l;
    o.voxels = std::move(g);
    SetGeometry(map, o, config.centroid_min_samples);
    objects.push_back(std::move(o));
  }
  return objects;
}

}  // namespace

std::vector<MapObject> ExtractObjects(const VoxelMap& map, const LabelClouds& clouds,
                                      const std::vector<std::string>& label_names,
                                      const std::vector<SupportPoint>& support, const ObjectConfig& config,
                                      const DetectionFootprints* footprints, BoxJoinReport* report) {
  BoxJoinReport boxes;
  Validate(config);
  if (static_cast<int>(label_names.size()) != clouds.num_labels()) {
    throw Error("ExtractObjects: label names do not match the label clouds");
  }
  for (const auto& [label, k] : config.expect) {
    if (std::find(label_names.begin(), label_names.end(), label) == label_names.end()) {
      throw UsageError("--expect", "label '" + label + "' is not in the map (its labels: " + JoinNames(label_names) + ")");
    }
  }
  const std::vector<std::vector<uint32_t>> members = clouds.Members();
  std::vector<std::vector<Eigen::Vector3f>> by_label_support(clouds.num_labels());
  for (const SupportPoint& s : support) {
    if (s.label >= 0 && s.label < clouds.num_labels()) by_label_support[s.label].push_back(s.position_W);
  }
  // The labels are independent: config.threads threads take them one after
  // another, the largest first; the objects are numbered in label order after.
  std::vector<std::vector<MapObject>> per_label(clouds.num_labels());
  std::vector<BoxJoinReport> per_label_boxes(clouds.num_labels());
  std::vector<int> order(clouds.num_labels());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return members[a].size() > members[b].size(); });
  std::atomic<size_t> next{0};
  const auto work = [&] {
    for (size_t i; (i = next++) < order.size();) {
      const int l = order[i];
      const auto expected = config.expect.find(label_names[l]);
      per_label[l] = LabelObjects(map, members[l], l, by_label_support[l],
                                  expected == config.expect.end() ? 0 : expected->second, config, footprints,
                                  per_label_boxes[l]);
    }
  };
  std::vector<std::future<void>> helpers;
  for (int t = 1; t < std::min(config.threads, clouds.num_labels()); ++t) {
    helpers.push_back(std::async(std::launch::async, work));
  }
  work();
  for (auto& h : helpers) h.get();  // rethrows what a helper threw
  std::vector<MapObject> objects;
  for (int l = 0; l < clouds.num_labels(); ++l) {
    for (MapObject& o : per_label[l]) {
      o.id = static_cast<int>(objects.size()) + 1;
      objects.push_back(std::move(o));
    }
    boxes.joined += per_label_boxes[l].joined;
    boxes.dropped += per_label_boxes[l].dropped;
    boxes.split += per_label_boxes[l].split;
  }
  // Objects seen under look-alike labels are one (box_instances.hpp).
  if (footprints) {
    for (size_t o : MergeLookAlikes(map, objects, *footprints, config)) {
      SetGeometry(map, objects[o], config.centroid_min_samples);
    }
    const size_t before = objects.size();
    objects.erase(std::remove_if(objects.begin(), objects.end(), [](const MapObject& o) { return o.voxels.empty(); }),
                  objects.end());
    boxes.look_alikes = static_cast<int>(before - objects.size());
  }
  // Support points: the object holding their voxel, same label. The
  // support voxels are hashed (few), the objects' voxels scanned once.
  std::unordered_map<uint64_t, std::vector<size_t>> support_at;  // (voxel, label) -> support points
  for (size_t i = 0; i < support.size(); ++i) {
    const int64_t v = map.Find(map.KeyOf(support[i].position_W));
    if (v >= 0) support_at[(static_cast<uint64_t>(v) << 16) | static_cast<uint16_t>(support[i].label)].push_back(i);
  }
  std::vector<double> score_sum(objects.size(), 0.0);
  for (size_t o = 0; o < objects.size() && !support_at.empty(); ++o) {
    for (uint32_t v : objects[o].voxels) {
      const auto it = support_at.find((static_cast<uint64_t>(v) << 16) | static_cast<uint16_t>(objects[o].label));
      if (it == support_at.end()) continue;
      for (size_t i : it->second) {
        objects[o].support.push_back(support[i].id);
        score_sum[o] += support[i].score;
      }
    }
    std::sort(objects[o].support.begin(), objects[o].support.end());
  }
  for (size_t i = 0; i < objects.size(); ++i) {
    if (!objects[i].support.empty()) objects[i].score = score_sum[i] / objects[i].support.size();
  }
  // Objects whose posts the detector scored low on average are no objects;
  // the others are numbered again from 1.
  std::vector<MapObject> kept;
  for (MapObject& o : objects) {
    if (o.score >= 0 && o.score < config.min_score) continue;
    o.id = static_cast<int>(kept.size()) + 1;
    kept.push_back(std::move(o));
  }
  if (report) *report = boxes;
  return kept;
}

void AddViewingFrames(std::vector<MapObject>& objects, const std::vector<Eigen::Isometry3d>& poses_T_W_C,
                      const Intrinsics& k, const ObjectConfig& config) {
  for (MapObject& o : objects) {
    o.frames.clear();
    for (size_t f = 0; f < poses_T_W_C.size(); ++f) {
      const Eigen::Vector3d p_C = poses_T_W_C[f].inverse() * o.centroid_W.cast<double>();
      if (!(p_C.z() > 0.05) || p_C.z() > config.max_view_depth_m) continue;
      const double u = k.fx * p_C.x() / p_C.z() + k.cx, v = k.fy * p_C.y() / p_C.z() + k.cy;
      if (u >= 0 && v >= 0 && u < k.width && v < k.height) o.frames.push_back(static_cast<int>(f));
    }
  }
}

}  // namespace semap
