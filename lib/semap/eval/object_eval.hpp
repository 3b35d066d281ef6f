// Object-instance evaluation: the instances a map's objects step found
// (objects.json) against a synthetic sequence's observed instances
// (gt_objects.json). Per label, predicted and ground-truth instances are
// paired by centroid distance with an optimal assignment (Hungarian method,
// assignment.hpp), pairs farther apart than match_distance_m not allowed.
// Ground-truth instances seen with fewer than min_voxels voxels are "small":
// a prediction may match one (it is then neither an extra nor counted) but
// missing one is no error.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "semap/io/object_records.hpp"

namespace semap {

struct ObjectEvalConfig {
  int min_voxels = 500;           ///< ground-truth instances with fewer observed voxels are small (optional) [voxels]
  double match_distance_m = 0.5;  ///< largest centroid distance of a matched pair [m]
};

/// Throws UsageError("--min-voxels") when min_voxels < 0, UsageError("--match-distance")
/// unless match_distance_m is finite and > 0.
void Validate(const ObjectEvalConfig& config);

struct ObjectMatch {
  int pred_id = 0;
  int gt_id = 0;
  bool small = false;             ///< the ground-truth instance is small
  double centroid_error_m = 0.0;  ///< [m]
};

struct LabelObjectScore {
  std::string label;
  int gt = 0;             ///< ground-truth instances with >= min_voxels voxels
  int gt_small = 0;       ///< smaller ground-truth instances
  int predicted = 0;      ///< every predicted instance
  int matched = 0;        ///< predictions paired with a (not small) ground-truth instance
  int matched_small = 0;  ///< predictions paired with a small one
  int missed = 0;         ///< gt - matched
  int extra = 0;          ///< predicted - matched - matched_small
  int count_error = 0;    ///< predicted - matched_small - gt (> 0: too many instances)
  double mean_centroid_error_m = 0.0;  ///< over the `matched` pairs; 0 when none [m]
  double max_centroid_error_m = 0.0;   ///< [m]
  std::vector<ObjectMatch> matches;    ///< every pair, small ones included, by ground-truth id
};

struct ObjectScores {
  ObjectEvalConfig config;
  std::vector<LabelObjectScore> labels;  ///< every label of either side, by name
  LabelObjectScore total;  ///< "total": sums over the labels; centroid errors over all matched pairs; no matches listed
  int abs_count_error = 0;  ///< sum over the labels of |count_error|
};

/// Scores `predicted` against `gt`; labels are compared by name. Throws
/// UsageError as Validate.
ObjectScores EvaluateObjects(const std::vector<ObjectRecord>& predicted, const std::vector<GroundTruthObject>& gt,
                             const ObjectEvalConfig& config);

}  // namespace semap
