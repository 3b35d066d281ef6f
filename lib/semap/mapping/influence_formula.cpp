#include "semap/mapping/influence_formula.hpp"

#include <algorithm>
#include <cmath>

#include "semap/base/error.hpp"
#include "semap/mapping/mapping_settings.hpp"

namespace semap {

InfluenceKind ParseInfluenceKind(const std::string& name) {
  if (name == "linear") return InfluenceKind::kLinear;
  if (name == "gaussian") return InfluenceKind::kGaussian;
  throw UsageError("--influence", "expected 'linear' or 'gaussian', got '" + name + "'");
}

const char* ToString(InfluenceKind kind) { return kind == InfluenceKind::kLinear ? "linear" : "gaussian"; }

PostIndexKind ParsePostIndexKind(const std::string& name) {
  if (name == "cells") return PostIndexKind::kCells;
  if (name == "kdtree") return PostIndexKind::kKdTree;
  throw UsageError("--post-index", "expected 'cells' or 'kdtree', got '" + name + "'");
}

const char* ToString(PostIndexKind kind) { return kind == PostIndexKind::kCells ? "cells" : "kdtree"; }

void Validate(const InfluenceConfig& config) {
  InfluenceConfig copy = config;  // the table binds to fields
  CheckSettings(Settings(copy));
  if (config.threads < 1) throw UsageError("threads", "must be >= 1");
  if (config.index != PostIndexKind::kCells && config.index != PostIndexKind::kKdTree) {
    throw UsageError("--post-index", "must be cells or kdtree");
  }
}

double LabelInfluence(const LabeledDistance* posts, int n, const InfluenceConfig& config) {
  const double radius = config.radius_m;
  double sum = 0.0;
  if (config.kind == InfluenceKind::kLinear) {
    // Sec. IV-C, linear: the n-th root of the mean of (D - d) / D.
    for (int i = 0; i < n; ++i) {
      const double w = config.score_weight ? posts[i].weight : 1.0;
      sum += w * (radius - std::sqrt(static_cast<double>(posts[i].dist2_m2)));
    }
    const double base = std::max(0.0, sum / (n * radius));
    return n == 1 ? base : std::pow(base, 1.0 / n);
  }
  // Sec. IV-C, gaussian: eps shrinks with sqrt(n).
  const double k = config.epsilon_per_m2 / std::sqrt(static_cast<double>(n));
  for (int i = 0; i < n; ++i) {
    const double w = config.score_weight ? posts[i].weight : 1.0;
    sum += w * std::exp(-k * posts[i].dist2_m2);
  }
  return sum / n;
}

void StrongestLabelOfGrouped(const LabeledDistance* nb, int n, const InfluenceConfig& config, int32_t* label,
                             float* influence) {
  double best = -1.0;
  int32_t best_label = -1;
  for (int begin = 0; begin < n;) {
    int end = begin + 1;
    while (end < n && nb[end].label == nb[begin].label) ++end;
    const double value = LabelInfluence(nb + begin, end - begin, config);
    if (value > best) {  // strict: a tie keeps the smaller label
      best = value;
      best_label = nb[begin].label;
    }
    begin = end;
  }
  *label = best_label >= 0 && best >= config.min_influence ? best_label : -1;
  *influence = best_label >= 0 ? static_cast<float>(best) : 0.0f;
}

void StrongestLabel(LabeledDistance* nb, int n, const InfluenceConfig& config, int32_t* label, float* influence) {
  // Insertion sort by label (stable; n is small).
  for (int i = 1; i < n; ++i) {
    const LabeledDistance v = nb[i];
    int j = i - 1;
    while (j >= 0 && nb[j].label > v.label) {
      nb[j + 1] = nb[j];
      --j;
    }
    nb[j + 1] = v;
  }
  StrongestLabelOfGrouped(nb, n, config, label, influence);
}

}  // namespace semap
