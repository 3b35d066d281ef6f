#include "semap/eval/semantic_eval.hpp"

#include <cmath>
#include <fstream>
#include <unordered_map>
#include <unordered_set>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

namespace semap {

namespace {

using VoxelSet = std::unordered_set<uint64_t>;

constexpr int64_t kAxisBits = 21;
constexpr int64_t kAxisOffset = int64_t{1} << (kAxisBits - 1);
constexpr int64_t kAxisMax = (int64_t{1} << kAxisBits) - 1;

uint64_t Pack(int64_t i, int64_t j, int64_t k) {
  return static_cast<uint64_t>(i) << (2 * kAxisBits) | static_cast<uint64_t>(j) << kAxisBits |
         static_cast<uint64_t>(k);
}

/// Voxel key of a point, offset to be non-negative; false when the point is
/// not finite or outside the representable range.
bool KeyOf(const pcl::PointXYZL& p, double inv_voxel, uint64_t& key) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
  int64_t cell[3];
  const float xyz[3] = {p.x, p.y, p.z};
  for (int a = 0; a < 3; ++a) {
    const double c = std::floor(xyz[a] * inv_voxel) + kAxisOffset;
    // Keep one voxel of margin on each side for the neighbourhood search.
    if (!(c >= 1 && c <= kAxisMax - 1)) return false;
    cell[a] = static_cast<int64_t>(c);
  }
  key = Pack(cell[0], cell[1], cell[2]);
  return true;
}

/// Voxels of `of` that have a voxel of `in` in their 3x3x3 neighbourhood.
size_t CountMatched(const VoxelSet& of, const VoxelSet& in) {
  const uint64_t mask = kAxisMax;
  size_t matched = 0;
  for (uint64_t key : of) {
    const int64_t i = static_cast<int64_t>(key >> (2 * kAxisBits) & mask);
    const int64_t j = static_cast<int64_t>(key >> kAxisBits & mask);
    const int64_t k = static_cast<int64_t>(key & mask);
    bool found = false;
    for (int64_t di = -1; di <= 1 && !found; ++di) {
      for (int64_t dj = -1; dj <= 1 && !found; ++dj) {
        for (int64_t dk = -1; dk <= 1 && !found; ++dk) {
          found = in.count(Pack(i + di, j + dj, k + dk)) > 0;
        }
      }
    }
    matched += found;
  }
  return matched;
}

}  // namespace

SemanticScores EvaluateSemantic(const pcl::PointCloud<pcl::PointXYZL>& pred,
                                const std::vector<std::string>& pred_classes,
                                const pcl::PointCloud<pcl::PointXYZL>& gt,
                                const std::vector<std::string>& gt_classes, double tolerance_m) {
  if (!(tolerance_m > 0.0) || !std::isfinite(tolerance_m)) {
    throw UsageError("--tolerance", "must be a positive number of metres");
  }
  SemanticScores scores;
  scores.tolerance_m = tolerance_m;
  const double inv_voxel = 1.0 / tolerance_m;

  // Predicted class index -> ground-truth class index by name (-1: none).
  std::unordered_map<std::string, int> gt_index;
  for (size_t c = 1; c < gt_classes.size(); ++c) gt_index.emplace(gt_classes[c], static_cast<int>(c));
  std::vector<int> pred_to_gt(pred_classes.size(), -1);
  for (size_t c = 0; c < pred_classes.size(); ++c) {
    const auto it = gt_index.find(pred_classes[c]);
    if (it != gt_index.end()) {
      pred_to_gt[c] = it->second;
    } else if (pred_classes[c] != "background") {
      scores.unmatched_predicted.push_back(pred_classes[c]);
    }
  }

  std::vector<VoxelSet> pred_voxels(gt_classes.size()), gt_voxels(gt_classes.size());
  uint64_t key = 0;
  for (const pcl::PointXYZL& p : pred) {
    if (p.label >= pred_classes.size() || !KeyOf(p, inv_voxel, key)) {
      ++scores.ignored_points;
      continue;
    }
    const int c = pred_to_gt[p.label];
    if (c > 0) pred_voxels[c].insert(key);
  }
  for (const pcl::PointXYZL& p : gt) {
    if (p.label >= gt_classes.size() || !KeyOf(p, inv_voxel, key)) {
      ++scores.ignored_points;
      continue;
    }
    if (p.label > 0) gt_voxels[p.label].insert(key);
  }

  double iou_sum = 0.0;
  for (size_t c = 1; c < gt_classes.size(); ++c) {
    ClassScore s;
    s.name = gt_classes[c];
    s.predicted_voxels = pred_voxels[c].size();
    s.gt_voxels = gt_voxels[c].size();
    if (s.predicted_voxels > 0) {
      s.precision = static_cast<double>(CountMatched(pred_voxels[c], gt_voxels[c])) / s.predicted_voxels;
    }
    if (s.gt_voxels > 0) {
      s.recall = static_cast<double>(CountMatched(gt_voxels[c], pred_voxels[c])) / s.gt_voxels;
    }
    const double denominator = s.precision + s.recall - s.precision * s.recall;
    s.iou = denominator > 0.0 ? s.precision * s.recall / denominator : 0.0;
    if (s.gt_voxels > 0) {
      iou_sum += s.iou;
      ++scores.scored_classes;
    }
    scores.classes.push_back(s);
  }
  scores.mean_iou = scores.scored_classes > 0 ? iou_sum / scores.scored_classes : 0.0;
  return scores;
}

std::vector<std::string> ReadClassList(const std::string& path) {
  std::ifstream in = OpenText(path, "class list");
  std::vector<std::string> names;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    names.push_back(line);
  }
  while (!names.empty() && names.back().empty()) names.pop_back();
  if (names.empty()) throw InputError(path, "class list is empty");
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty()) throw InputError(path, static_cast<int>(i + 1), "empty class name");
  }
  return names;
}

}  // namespace semap
