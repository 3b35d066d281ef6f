// The influence formulas of the posts method (Sec. IV-C of "An Efficient
// Probability-Based Method of Fusing Mapping Data with Neural Network Object
// Detection Labels") and their settings. For a point x and a label, P is the
// set of that label's posts with ||x - p|| <= D; the label of strongest
// influence wins. Distances in metres; neighbours carry squared distances.
#pragma once

#include <cstdint>
#include <string>

namespace semap {

enum class InfluenceKind {
  kLinear,    ///< I_e = ( sum_p (D - ||x-p||) / (|P| D) )^(1/|P|)
  kGaussian,  ///< I_r = (1/|P|) sum_p exp(-(eps / sqrt|P|) ||x-p||^2)
};

/// "linear" or "gaussian"; throws UsageError("--influence") otherwise.
InfluenceKind ParseInfluenceKind(const std::string& name);
const char* ToString(InfluenceKind kind);

/// The radius search behind the labeling: both give identical labels.
enum class PostIndexKind {
  kCells,   ///< static cell list of edge D (influence.hpp PostIndex; the faster one)
  kKdTree,  ///< PCL KdTreeFLANN radius search, as the paper describes (post_kdtree.hpp)
};

/// "cells" or "kdtree"; throws UsageError("--post-index") otherwise.
PostIndexKind ParsePostIndexKind(const std::string& name);
const char* ToString(PostIndexKind kind);

struct InfluenceConfig {
  double radius_m = 0.1;          ///< D: posts farther than this have no influence [m]
  InfluenceKind kind = InfluenceKind::kLinear;  ///< formula
  /// eps of the gaussian formula [1/m^2]; 200 gives a single post exp(-2) = 0.14
  /// at 0.1 m and 0.61 at 5 cm.
  double epsilon_per_m2 = 200.0;
  bool score_weight = false;      ///< multiply each post's term by its weight (score)
  double min_influence = 0.1;     ///< points below this stay unlabeled [0..1 for unit weights]
  int threads = 2;                ///< worker threads of LabelPoints
  PostIndexKind index = PostIndexKind::kCells;  ///< radius search of LabelPoints(points, posts, config)
};

/// Throws UsageError naming the flag (--radius, --epsilon, --min-influence).
void Validate(const InfluenceConfig& config);

/// One post near a point: its label, squared distance and weight.
struct LabeledDistance {
  int32_t label;
  float dist2_m2;  ///< squared distance [m^2]
  float weight;    ///< used when score_weight is set
};

/// Influence of one label's n >= 1 posts on a point (the formula of
/// config.kind, weighted by score when config.score_weight). Terms are summed
/// in the order given.
double LabelInfluence(const LabeledDistance* posts, int n, const InfluenceConfig& config);

/// The label of strongest influence among a point's neighbours, already
/// grouped by ascending label: -1 when below config.min_influence (ties:
/// smaller label); `influence` receives the best influence (0 without
/// neighbours).
void StrongestLabelOfGrouped(const LabeledDistance* neighbours, int n, const InfluenceConfig& config,
                             int32_t* label, float* influence);

/// Same for neighbours in any order: grouped by label in place first (stable).
void StrongestLabel(LabeledDistance* neighbours, int n, const InfluenceConfig& config, int32_t* label,
                    float* influence);

}  // namespace semap
