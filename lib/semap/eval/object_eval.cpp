#include "semap/eval/object_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

#include "semap/base/error.hpp"
#include "semap/eval/assignment.hpp"

namespace semap {

namespace {

/// The pairs of one label. Costs are tiered so that the optimal assignment
/// first makes as many allowed pairs as it can, then pairs as many
/// ground-truth instances that are not small as it can, then minimises the
/// sum of centroid distances: a distance d <= D costs d, a small instance
/// adds 2 D, a pair farther than D costs more than any set of allowed pairs.
std::vector<ObjectMatch> MatchLabel(const std::vector<const ObjectRecord*>& pred,
                                    const std::vector<const GroundTruthObject*>& gt,
                                    const std::vector<bool>& small, double match_distance_m) {
  const double D = match_distance_m;
  const double forbidden = 4.0 * D * static_cast<double>(std::min(pred.size(), gt.size()) + 1);
  Eigen::MatrixXd cost(pred.size(), gt.size());
  Eigen::MatrixXd distance(pred.size(), gt.size());
  for (size_t p = 0; p < pred.size(); ++p) {
    for (size_t g = 0; g < gt.size(); ++g) {
      const double d = (pred[p]->centroid_W - gt[g]->centroid_W).norm();
      distance(p, g) = d;
      cost(p, g) = d > D ? forbidden : d + (small[g] ? 2.0 * D : 0.0);
    }
  }
  const std::vector<int> column = MinCostAssignment(cost);
  std::vector<ObjectMatch> matches;
  for (size_t p = 0; p < pred.size(); ++p) {
    const int g = column[p];
    if (g < 0 || distance(p, g) > D) continue;
    matches.push_back({pred[p]->id, gt[g]->id, small[g], distance(p, g)});
  }
  std::sort(matches.begin(), matches.end(), [](const ObjectMatch& a, const ObjectMatch& b) { return a.gt_id < b.gt_id; });
  return matches;
}

void AddErrors(LabelObjectScore& s, const std::vector<ObjectMatch>& matches) {
  double sum = 0.0;
  int n = 0;
  for (const ObjectMatch& m : matches) {
    if (m.small) continue;
    sum += m.centroid_error_m;
    ++n;
    s.max_centroid_error_m = std::max(s.max_centroid_error_m, m.centroid_error_m);
  }
  s.mean_centroid_error_m = n > 0 ? sum / n : 0.0;
}

}  // namespace

void Validate(const ObjectEvalConfig& config) {
  if (config.min_voxels < 0) throw UsageError("--min-voxels", "must not be negative");
  if (!(config.match_distance_m > 0.0) || !std::isfinite(config.match_distance_m)) {
    throw UsageError("--match-distance", "must be a positive distance in metres");
  }
}

ObjectScores EvaluateObjects(const std::vector<ObjectRecord>& predicted, const std::vector<GroundTruthObject>& gt,
                             const ObjectEvalConfig& config) {
  Validate(config);
  ObjectScores scores;
  scores.config = config;
  std::set<std::string> names;
  for (const ObjectRecord& o : predicted) names.insert(o.label);
  for (const GroundTruthObject& o : gt) names.insert(o.label);
  scores.total.label = "total";
  std::vector<ObjectMatch> all_matches;
  for (const std::string& name : names) {
    LabelObjectScore s;
    s.label = name;
    std::vector<const ObjectRecord*> pred_of;
    std::vector<const GroundTruthObject*> gt_of;
    std::vector<bool> small;
    for (const ObjectRecord& o : predicted) {
      if (o.label == name) pred_of.push_back(&o);
    }
    for (const GroundTruthObject& o : gt) {
      if (o.label != name) continue;
      gt_of.push_back(&o);
      small.push_back(o.voxels < static_cast<size_t>(config.min_voxels));
      ++(small.back() ? s.gt_small : s.gt);
    }
    s.predicted = static_cast<int>(pred_of.size());
    s.matches = MatchLabel(pred_of, gt_of, small, config.match_distance_m);
    for (const ObjectMatch& m : s.matches) ++(m.small ? s.matched_small : s.matched);
    s.missed = s.gt - s.matched;
    s.extra = s.predicted - s.matched - s.matched_small;
    s.count_error = s.predicted - s.matched_small - s.gt;
    AddErrors(s, s.matches);
    all_matches.insert(all_matches.end(), s.matches.begin(), s.matches.end());

    LabelObjectScore& t = scores.total;
    t.gt += s.gt, t.gt_small += s.gt_small, t.predicted += s.predicted;
    t.matched += s.matched, t.matched_small += s.matched_small;
    t.missed += s.missed, t.extra += s.extra, t.count_error += s.count_error;
    scores.abs_count_error += std::abs(s.count_error);
    scores.labels.push_back(std::move(s));
  }
  AddErrors(scores.total, all_matches);
  return scores;
}

}  // namespace semap
