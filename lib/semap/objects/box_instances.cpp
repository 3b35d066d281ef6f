#include "semap/objects/box_instances.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <iterator>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

namespace semap {

namespace {

// One detector box of a label as it reached the label's groups: its frame,
// its ends on each group it reached (by group) and on any group.
struct BoxReach {
  uint32_t frame = 0;
  int in_groups = 0;
  std::vector<std::pair<int, int>> ends;  // (group, ends)
  std::vector<Eigen::Vector3f> mean_W;    // per entry of ends: their mean position [m]
};

// The boxes of `label` that reached any of `groups`, in the footprints'
// order (frame by frame). Only the voxels of beam ends are hashed.
std::vector<BoxReach> ReachOfBoxes(const VoxelMap& map, const std::vector<std::vector<uint32_t>>& groups,
                                   const DetectionFootprints& fp, uint16_t label) {
  std::unordered_map<uint32_t, int> group_at;  // voxel of a beam end -> group
  std::vector<int64_t> voxel_of_end;            // the label's ends, box by box
  for (size_t b = 0; b < fp.boxes(); ++b) {
    if (fp.label(b) != label) continue;
    for (size_t e = fp.begin(b); e < fp.end(b); ++e) {
      voxel_of_end.push_back(map.Find(map.KeyOf(fp.ends()[e])));
      if (voxel_of_end.back() >= 0) group_at.emplace(static_cast<uint32_t>(voxel_of_end.back()), -1);
    }
  }
  std::vector<BoxReach> boxes;
  if (group_at.empty()) return boxes;
  for (size_t g = 0; g < groups.size(); ++g) {
    for (uint32_t v : groups[g]) {
      const auto it = group_at.find(v);
      if (it != group_at.end()) it->second = static_cast<int>(g);
    }
  }
  std::vector<int> ends_in(groups.size(), 0), touched;
  std::vector<Eigen::Vector3f> sum(groups.size(), Eigen::Vector3f::Zero());
  size_t end_index = 0;
  for (size_t b = 0; b < fp.boxes(); ++b) {
    if (fp.label(b) != label) continue;
    BoxReach r;
    r.frame = fp.frame(b);
    touched.clear();
    for (size_t e = fp.begin(b); e < fp.end(b); ++e) {
      const int64_t v = voxel_of_end[end_index++];
      const int g = v < 0 ? -1 : group_at[static_cast<uint32_t>(v)];
      if (g < 0) continue;
      ++r.in_groups;
      if (ends_in[g]++ == 0) touched.push_back(g);
      sum[g] += fp.ends()[e];
    }
    std::sort(touched.begin(), touched.end());
    for (int g : touched) {
      r.ends.emplace_back(g, ends_in[g]);
      r.mean_W.push_back(sum[g] / static_cast<float>(ends_in[g]));
      ends_in[g] = 0, sum[g].setZero();
    }
    if (r.in_groups > 0) boxes.push_back(std::move(r));
  }
  return boxes;
}

// Per group, the groups that two boxes of one frame reached mostly, one
// each, with it (their ends there at least min_distance_m apart, mean to
// mean): a detector gives one box per object and frame.
std::vector<std::vector<int>> ApartFrom(const std::vector<BoxReach>& boxes, size_t groups, const ObjectConfig& config,
                                        double min_distance_m) {
  std::unordered_set<uint64_t> apart;  // pairs (smaller << 32 | larger)
  std::vector<std::pair<int, Eigen::Vector3f>> led_in_frame;
  for (size_t i = 0; i < boxes.size(); ++i) {
    const BoxReach& r = boxes[i];
    if (i == 0 || r.frame != boxes[i - 1].frame) led_in_frame.clear();
    for (size_t j = 0; j < r.ends.size(); ++j) {
      const auto [g, ends] = r.ends[j];
      if (ends < config.box_min_ends || 2 * ends <= r.in_groups) continue;
      for (const auto& [other, mean_W] : led_in_frame) {
        if (other != g && (mean_W - r.mean_W[j]).norm() >= min_distance_m) {
          apart.insert((static_cast<uint64_t>(std::min(other, g)) << 32) | static_cast<uint32_t>(std::max(other, g)));
        }
      }
      led_in_frame.emplace_back(g, r.mean_W[j]);
    }
  }
  std::vector<std::vector<int>> apart_from(groups);
  for (const uint64_t key : apart) {
    const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xFFFFFFFFu);
    apart_from[a].push_back(b), apart_from[b].push_back(a);
  }
  return apart_from;
}

}  // namespace

std::vector<std::vector<int>> PiecesApartByBoxes(const VoxelMap& map, const std::vector<std::vector<uint32_t>>& groups,
                                                 const DetectionFootprints& fp, uint16_t label,
                                                 const ObjectConfig& config) {
  return ApartFrom(ReachOfBoxes(map, groups, fp, label), groups.size(), config, config.split_m);
}

void JoinByBoxes(const VoxelMap& map, std::vector<std::vector<uint32_t>>& groups, const DetectionFootprints& fp,
                 uint16_t label, const ObjectConfig& config, BoxJoinReport& report) {
  const std::vector<BoxReach> boxes = ReachOfBoxes(map, groups, fp, label);
  if (boxes.empty()) return;
  auto pair_key = [](int a, int b) {
    return (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
  };
  std::vector<int> reached(groups.size(), 0);  // boxes per group
  std::vector<uint8_t> led_once(groups.size(), 0);  // a box reached it mostly
  std::unordered_map<uint64_t, int> together;   // pair -> boxes that reached both
  std::vector<int> hit;
  for (const BoxReach& r : boxes) {
    hit.clear();
    for (const auto& [g, ends] : r.ends) {
      if (ends < config.box_min_ends) continue;
      hit.push_back(g);
      if (2 * ends > r.in_groups) led_once[g] = 1;
    }
    for (size_t a = 0; a < hit.size(); ++a) {
      ++reached[hit[a]];
      for (size_t c = a + 1; c < hit.size(); ++c) ++together[pair_key(hit[a], hit[c])];
    }
  }
  // Joins in key order (independent of the hash's order), each only when no
  // member of the one set is apart from a member of the other: the apart
  // partners of the smaller set's members are looked up (few per piece).
  const std::vector<std::vector<int>> apart_from = ApartFrom(boxes, groups.size(), config, 0.0);
  std::vector<std::vector<int>> members(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) members[g] = {static_cast<int>(g)};
  std::vector<int> set_of(groups.size());
  std::iota(set_of.begin(), set_of.end(), 0);
  std::vector<std::pair<uint64_t, int>> pairs(together.begin(), together.end());
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [key, both] : pairs) {
    const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xFFFFFFFFu);
    // Two boxes at least, or the one box that alone reached the one of
    // them, mostly (not a wall that a desk's box reached behind it).
    const int fewer = std::min(reached[a], reached[b]);
    const bool one_box = both == 1 && fewer == 1 && led_once[reached[a] == 1 ? a : b];
    if ((both < 2 && !one_box) || both < config.box_share * fewer) continue;
    const int sa = set_of[a], sb = set_of[b];
    if (sa == sb) continue;
    const int small = members[sa].size() <= members[sb].size() ? sa : sb, other = small == sa ? sb : sa;
    bool separate = false;
    for (int x : members[small]) {
      for (int y : apart_from[x]) separate = separate || set_of[y] == other;
    }
    if (separate) continue;
    const int keep = std::min(sa, sb), gone = std::max(sa, sb);
    for (int y : members[gone]) set_of[y] = keep;
    members[keep].insert(members[keep].end(), members[gone].begin(), members[gone].end());
    members[gone].clear();
  }
  // A joined set that boxes reached but none mostly is other objects' spill.
  std::vector<uint8_t> reached_any(groups.size(), 0), led(groups.size(), 0);
  std::vector<int> ends_in_set(groups.size(), 0);
  for (const BoxReach& r : boxes) {
    for (const auto& [g, ends] : r.ends) ends_in_set[set_of[g]] += ends, reached_any[set_of[g]] = 1;
    for (const auto& [g, ends] : r.ends) {
      if (2 * ends_in_set[set_of[g]] > r.in_groups) led[set_of[g]] = 1;
    }
    for (const auto& [g, ends] : r.ends) ends_in_set[set_of[g]] = 0;
  }
  for (size_t g = 0; g < groups.size(); ++g) {
    const int s = set_of[g];
    if (s != static_cast<int>(g)) {
      groups[s].insert(groups[s].end(), groups[g].begin(), groups[g].end());
      groups[g].clear();
      ++report.joined;
    }
  }
  for (size_t g = 0; g < groups.size(); ++g) {
    if (reached_any[g] && !led[g] && !groups[g].empty()) groups[g].clear(), ++report.dropped;
  }
}

std::vector<int> ObjectsPerGroupByApartPieces(const std::vector<uint32_t>& voxels, const std::vector<int>& piece_of,
                                              const std::vector<std::vector<int>>& apart_from,
                                              const std::vector<std::vector<uint32_t>>& groups) {
  std::vector<int> objects(groups.size(), 1);
  std::vector<int> pieces, chosen;
  for (size_t g = 0; g < groups.size(); ++g) {
    pieces.clear();
    for (uint32_t v : groups[g]) {
      const auto it = std::lower_bound(voxels.begin(), voxels.end(), v);
      if (it == voxels.end() || *it != v) continue;
      const int p = piece_of[static_cast<size_t>(it - voxels.begin())];
      if (p >= 0 && !apart_from[p].empty() && (pieces.empty() || pieces.back() != p)) pieces.push_back(p);
    }
    std::sort(pieces.begin(), pieces.end());
    pieces.erase(std::unique(pieces.begin(), pieces.end()), pieces.end());
    auto is_apart = [&](int p, int q) {
      return std::find(apart_from[p].begin(), apart_from[p].end(), q) != apart_from[p].end();
    };
    // In order, of the pieces apart from another one of the group, each
    // apart from every one chosen before it.
    chosen.clear();
    for (int p : pieces) {
      if (std::none_of(pieces.begin(), pieces.end(), [&](int q) { return is_apart(p, q); })) continue;
      if (std::all_of(chosen.begin(), chosen.end(), [&](int q) { return is_apart(p, q); })) chosen.push_back(p);
    }
    objects[g] = std::max(1, static_cast<int>(chosen.size()));
  }
  return objects;
}

std::vector<int> ObjectsPerGroupByBoxes(const VoxelMap& map, const std::vector<std::vector<uint32_t>>& groups,
                                        const DetectionFootprints& fp, uint16_t label, const ObjectConfig& config) {
  const std::vector<BoxReach> boxes = ReachOfBoxes(map, groups, fp, label);
  // Per group and frame, the boxes that reached it mostly with their ends'
  // means at least split_m apart (a box hidden behind another object reaches
  // that object mostly, near where the object's own box does);
  // frames_with[g][n - 1] = the frames with n or more.
  std::vector<std::vector<int>> frames_with(groups.size());
  std::vector<std::vector<Eigen::Vector3f>> leaders(groups.size());
  std::vector<int> led_groups;
  for (size_t i = 0; i < boxes.size(); ++i) {
    for (size_t j = 0; j < boxes[i].ends.size(); ++j) {
      const auto [g, ends] = boxes[i].ends[j];
      if (ends < config.box_min_ends || 2 * ends <= boxes[i].in_groups) continue;
      const Eigen::Vector3f& m = boxes[i].mean_W[j];
      const bool apart = std::all_of(leaders[g].begin(), leaders[g].end(), [&](const Eigen::Vector3f& o) {
        return (o - m).norm() >= config.split_m;
      });
      if (!apart) continue;
      if (leaders[g].empty()) led_groups.push_back(g);
      leaders[g].push_back(m);
    }
    if (i + 1 < boxes.size() && boxes[i + 1].frame == boxes[i].frame) continue;
    for (int g : led_groups) {
      const int n = static_cast<int>(leaders[g].size());
      if (static_cast<int>(frames_with[g].size()) < n) frames_with[g].resize(n, 0);
      for (int k = 0; k < n; ++k) ++frames_with[g][k];
      leaders[g].clear();
    }
    led_groups.clear();
  }
  std::vector<int> objects(groups.size(), 1);
  for (size_t g = 0; g < groups.size(); ++g) {
    while (objects[g] < static_cast<int>(frames_with[g].size()) && frames_with[g][objects[g]] >= 2) ++objects[g];
  }
  return objects;
}

std::vector<size_t> MergeLookAlikes(const VoxelMap& map, std::vector<MapObject>& objects,
                                    const DetectionFootprints& fp, const ObjectConfig& config) {
  std::vector<size_t> grown;
  if (config.look_alike_share <= 0 || objects.size() < 2) return grown;
  // The frames whose boxes of an object's label reached it, increasing.
  std::vector<int64_t> end_voxel(fp.ends().size());  // each beam end's voxel, looked up once
  std::unordered_map<uint32_t, int> object_at;       // voxel of a beam end -> object
  for (size_t e = 0; e < fp.ends().size(); ++e) {
    end_voxel[e] = map.Find(map.KeyOf(fp.ends()[e]));
    if (end_voxel[e] >= 0) object_at.emplace(static_cast<uint32_t>(end_voxel[e]), -1);
  }
  for (size_t o = 0; o < objects.size(); ++o) {
    for (uint32_t v : objects[o].voxels) {
      const auto it = object_at.find(v);
      if (it != object_at.end()) it->second = static_cast<int>(o);
    }
  }
  std::vector<std::vector<uint32_t>> frames(objects.size());
  std::unordered_map<uint64_t, int> shared;  // (a, b): boxes of b's label that reached both a and b
  std::unordered_map<int, int> ends_in;
  std::vector<int> reached;
  for (size_t b = 0; b < fp.boxes(); ++b) {
    ends_in.clear();
    for (size_t e = fp.begin(b); e < fp.end(b); ++e) {
      const int o = end_voxel[e] < 0 ? -1 : object_at[static_cast<uint32_t>(end_voxel[e])];
      if (o >= 0) ++ends_in[o];
    }
    reached.clear();
    for (const auto& [o, ends] : ends_in) {
      if (ends < config.box_min_ends) continue;
      reached.push_back(o);
      if (objects[o].label == fp.label(b)) frames[o].push_back(fp.frame(b));
    }
    for (int o : reached) {
      for (int p : reached) {
        if (objects[p].label == fp.label(b) && objects[o].label != fp.label(b)) {
          ++shared[(static_cast<uint64_t>(o) << 32) | static_cast<uint32_t>(p)];
        }
      }
    }
  }
  for (auto& f : frames) {  // footprints come frame by frame; sorted all the same
    std::sort(f.begin(), f.end());
    f.erase(std::unique(f.begin(), f.end()), f.end());
  }
  auto inside_share = [&](const MapObject& a, const MapObject& b) {
    const Eigen::Vector3f margin = Eigen::Vector3f::Constant(0.05f);
    const Eigen::Vector3f lo = b.aabb_min_W - margin, hi = b.aabb_max_W + margin;
    // Objects whose boxes do not meet share nothing (most pairs of a large map).
    if ((a.aabb_max_W.array() < lo.array()).any() || (a.aabb_min_W.array() > hi.array()).any()) return 0.0;
    size_t inside = 0;
    for (uint32_t v : a.voxels) {
      const Eigen::Vector3f p = map.Position(v);
      inside += (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    }
    return static_cast<double>(inside) / static_cast<double>(a.voxels.size());
  };
  auto seen_together = [](const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
    for (size_t i = 0, j = 0; i < a.size() && j < b.size();) {
      if (a[i] == b[j]) return true;
      a[i] < b[j] ? ++i : ++j;
    }
    return false;
  };
  std::vector<uint8_t> grew(objects.size(), 0);
  for (size_t a = 0; a < objects.size(); ++a) {
    for (size_t b = 0; b < objects.size(); ++b) {
      MapObject &oa = objects[a], &ob = objects[b];
      if (a == b || oa.voxels.empty() || ob.voxels.empty() || oa.label == ob.label) continue;
      if (frames[a].empty() || frames[b].empty() || seen_together(frames[a], frames[b])) continue;
      // a is the one that moves: fewer frames, or as many and fewer voxels.
      if (frames[a].size() > frames[b].size() ||
          (frames[a].size() == frames[b].size() && oa.voxels.size() >= ob.voxels.size())) {
        continue;
      }
      // The same object: a lies in b's box, or boxes of b's label reached both.
      const auto it = shared.find((static_cast<uint64_t>(a) << 32) | static_cast<uint32_t>(b));
      const int in_one_box = it == shared.end() ? 0 : it->second;
      if (in_one_box < 2 && inside_share(oa, ob) < config.look_alike_share) continue;
      ob.voxels.insert(ob.voxels.end(), oa.voxels.begin(), oa.voxels.end());
      ob.aabb_min_W = ob.aabb_min_W.cwiseMin(oa.aabb_min_W), ob.aabb_max_W = ob.aabb_max_W.cwiseMax(oa.aabb_max_W);
      oa.voxels.clear();
      std::vector<uint32_t> both;
      std::set_union(frames[a].begin(), frames[a].end(), frames[b].begin(), frames[b].end(), std::back_inserter(both));
      frames[b] = std::move(both);
      grew[b] = 1, grew[a] = 0;
    }
  }
  for (size_t o = 0; o < objects.size(); ++o) {
    if (grew[o]) grown.push_back(o);
  }
  return grown;
}

}  // namespace semap
