// Trajectory evaluation with the TUM RGB-D benchmark conventions (Sturm et
// al., IROS 2012): estimated poses are associated with ground truth by
// nearest timestamp within max_dt; the absolute trajectory error (ATE) is
// measured after a rigid alignment without scale (Horn/Umeyama) of the
// associated positions; the relative pose error (RPE) compares the motion
// over a fixed time delta and is reported per second. Poses are T_W_C.
#pragma once

#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "semap/io/trajectory.hpp"

namespace semap {

struct TrajectoryEvalConfig {
  double max_dt_s = 0.02;     ///< association window between est and gt times [s]
  double rpe_delta_s = 1.0;   ///< time delta of the relative pose error [s]
};

/// Throws UsageError naming the flag ("--max-dt", "--delta").
void Validate(const TrajectoryEvalConfig& config);

struct AteResult {
  double rmse_m = 0.0;    ///< root mean square of the position errors [m]
  double mean_m = 0.0;    ///< [m]
  double median_m = 0.0;  ///< [m]
  double max_m = 0.0;     ///< [m]
  /// Aligns the estimate to the ground truth: p_gt ~ T_gt_est * p_est.
  Eigen::Isometry3d T_gt_est = Eigen::Isometry3d::Identity();
};

struct RpeResult {
  int pairs = 0;                     ///< pose pairs (i, j) with t_j - t_i ~ delta
  double trans_rmse_m_per_s = 0.0;   ///< RMSE of the translational drift [m/s]
  double rot_rmse_deg_per_s = 0.0;   ///< RMSE of the rotational drift [deg/s]
};

struct TrajectoryEvaluation {
  int estimated_poses = 0;
  int groundtruth_poses = 0;
  int associated = 0;  ///< estimated poses with a ground-truth pose within max_dt
  AteResult ate;
  RpeResult rpe;
};

/// Pairs (estimated index, ground-truth index): each estimated pose takes the
/// nearest unused ground-truth pose within max_dt (greedy by time difference,
/// as TUM's associate.py). Result sorted by estimated time.
std::vector<std::pair<int, int>> AssociatePoses(const Trajectory& estimated,
                                                const Trajectory& groundtruth, double max_dt_s);

/// ATE and RPE of `estimated` against `groundtruth` (both sorted by time).
/// Throws Error when fewer than 3 poses associate (no alignment is possible).
/// RPE: for every associated pose i, j is the associated pose whose time is
/// nearest to t_i + delta (pairs whose actual delta is off by more than 10 %
/// of delta are skipped); error E = (gt_i^-1 gt_j)^-1 (est_i^-1 est_j), its
/// translation norm and rotation angle are divided by t_j - t_i.
TrajectoryEvaluation EvaluateTrajectory(const Trajectory& estimated, const Trajectory& groundtruth,
                                        const TrajectoryEvalConfig& config = {});

}  // namespace semap
