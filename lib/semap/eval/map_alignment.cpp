#include "semap/eval/map_alignment.hpp"

#include <algorithm>
#include <cstdio>

#include "semap/base/error.hpp"
#include "semap/eval/trajectory_eval.hpp"

namespace semap {

AlignMode ParseAlignMode(const std::string& name) {
  if (name == "auto") return AlignMode::kAuto;
  if (name == "none") return AlignMode::kNone;
  throw UsageError("--align", "must be auto or none, not '" + name + "'");
}

MapAlignment AlignMapToGroundtruth(const Trajectory& map_poses, const Trajectory& groundtruth, AlignMode mode,
                                   double tolerance_m, double max_dt_s) {
  MapAlignment a;
  if (mode == AlignMode::kNone) {
    a.reason = "--align none";
    return a;
  }
  const auto pairs = AssociatePoses(map_poses, groundtruth, max_dt_s);
  a.associated = static_cast<int>(pairs.size());
  for (const auto& [e, g] : pairs) {
    a.offset_max_m = std::max(a.offset_max_m,
                              (map_poses[e].T_W_C.translation() - groundtruth[g].T_W_C.translation()).norm());
  }
  char text[160];
  if (a.offset_max_m <= tolerance_m) {
    std::snprintf(text, sizeof text, "the map's poses are within %.3g m of the ground truth", tolerance_m);
    a.reason = text;
    return a;
  }
  TrajectoryEvalConfig config;
  config.max_dt_s = max_dt_s;
  const TrajectoryEvaluation evaluation = EvaluateTrajectory(map_poses, groundtruth, config);
  a.applied = true;
  a.T_gt_map = evaluation.ate.T_gt_est;
  a.ate_rmse_m = evaluation.ate.rmse_m;
  std::snprintf(text, sizeof text, "the map's poses differ from the ground truth by up to %.3g m", a.offset_max_m);
  a.reason = text;
  return a;
}

}  // namespace semap
