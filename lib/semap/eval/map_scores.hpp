// The semantic scores of a `semap map` result directory against a sequence
// with ground truth (gt_labels.pcd + gt_classes.txt, written by semap synth):
// the merged map (map.pcd, or map.ply alone) is read with its classes.txt,
// moved into the ground truth's frame when its poses.txt says it is in
// another one (map_alignment.hpp), and scored by EvaluateSemantic.
#pragma once

#include <string>

#include "semap/eval/map_alignment.hpp"
#include "semap/eval/semantic_eval.hpp"

namespace semap {

struct MapScoreConfig {
  double tolerance_m = 0.03;           ///< voxel size of the comparison [m]
  AlignMode align = AlignMode::kAuto;  ///< move the map into the ground truth's frame when needed
  double max_dt_s = 0.02;              ///< pose association window of the alignment [s]
};

/// Throws UsageError naming the flag ("--tolerance", "--max-dt").
void Validate(const MapScoreConfig& config);

struct MapScores {
  SemanticScores scores;
  MapAlignment alignment;
};

/// True when `sequence_dir` holds the ground truth ScoreMapDirectory needs.
bool HasSemanticGroundTruth(const std::string& sequence_dir);

/// Scores the map in `map_dir` against the ground truth of `sequence_dir`.
/// Throws InputError naming the file for a missing or bad cloud or class
/// list, or a label without a class.
MapScores ScoreMapDirectory(const std::string& map_dir, const std::string& sequence_dir,
                            const MapScoreConfig& config = {});

}  // namespace semap
