// What one run of a batch left in its output directory, as a row of the
// summary table: read from the directory alone (so that a batch run and a
// run by another launcher followed by --collect give the same row). A row
// is "ok" only for a finished `semap map` result (atomic_file.hpp's marker,
// every file present, summary.json readable); ground truth in the sequence
// adds the ATE (groundtruth.txt vs poses.txt, trajectory_eval.hpp) and the
// semantic scores (gt_labels.pcd, map_scores.hpp); objects.json adds the
// objects per label.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "semap/batch/manifest.hpp"

namespace semap {

struct RunResult {
  int index = 0;        ///< 1-based entry number in the manifest (--only K)
  int line = 0;         ///< line in the manifest file (0: from a folder)
  std::string sequence;
  std::string output;
  bool ok = false;
  std::string error;                    ///< why it failed ("" when ok)
  std::optional<int> frames;            ///< frames integrated into the map
  std::optional<double> seconds;        ///< mapping + objects step + writing, as summary.json times them [s]
  std::optional<double> frames_per_s;   ///< summary.json's: frames integrated / mapping time [1/s]
  std::optional<double> ate_rmse_m;     ///< ATE RMSE of poses.txt against groundtruth.txt [m]
  std::optional<double> mean_iou;       ///< mean IoU against gt_labels.pcd
  std::vector<std::pair<std::string, double>> iou_per_class;   ///< ground-truth class -> IoU
  std::vector<std::pair<std::string, int>> objects_per_label;  ///< label -> instances in objects.json
};

/// The row of `entry` (`index` its 1-based number) from its output
/// directory. Never throws for a bad or missing result: the row is failed
/// and its error says why ("missing", "partial: map.pcd is missing", the
/// file and reason of a corrupt file).
RunResult ReadRunResult(const ManifestEntry& entry, int index);

/// A failed row for a run that reported `error` itself (the directory may
/// still hold an older result: it is not read).
RunResult FailedRunResult(const ManifestEntry& entry, int index, const std::string& error);

}  // namespace semap
