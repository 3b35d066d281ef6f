// A map in the ground truth's frame: semap map with ICP poses puts the world
// at the first camera, while a sequence's ground truth has its own world
// frame. The map's trajectory (poses.txt) and the ground truth give the rigid
// transform between the two (the Horn/Umeyama alignment of the ATE), which
// semap eval semantic applies to the map's points before scoring.
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "semap/io/trajectory.hpp"

namespace semap {

enum class AlignMode { kAuto, kNone };
AlignMode ParseAlignMode(const std::string& name);  ///< "auto"|"none"; UsageError("--align") otherwise

struct MapAlignment {
  bool applied = false;
  Eigen::Isometry3d T_gt_map = Eigen::Isometry3d::Identity();  ///< p_gt = T_gt_map * p_map
  int associated = 0;          ///< poses associated by time
  double offset_max_m = 0.0;   ///< largest position difference of associated poses, unaligned [m]
  double ate_rmse_m = 0.0;     ///< after the alignment [m]
  std::string reason;          ///< why it was (not) applied, for the report
};

/// kAuto: aligns when an associated pose differs from the ground truth by
/// more than `tolerance_m` (the map is then in another frame); kNone: never.
/// Throws Error (through EvaluateTrajectory) when fewer than 3 poses
/// associate and an alignment is needed.
MapAlignment AlignMapToGroundtruth(const Trajectory& map_poses, const Trajectory& groundtruth, AlignMode mode,
                                   double tolerance_m, double max_dt_s);

}  // namespace semap
