// Loop closure of a tracked sequence: the loop edges found between keyframes
// (features matched and verified by RANSAC, see Tracker) and a pose graph
// over every frame's odometry and those edges (pose_graph.hpp), optimized
// once after the last frame. Frames whose registration failed hang on weak
// edges and move with their neighbours.
#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace semap {

struct FrameRegistration;

struct LoopClosureConfig {
  bool enabled = true;            ///< detect loops and optimize the poses (--loop-closure)
  double search_radius_m = 2.0;   ///< keyframes whose camera is this close are loop candidates [m] (--loop-radius)
  double max_angle_deg = 60.0;    ///< ... and whose optical axis is within this angle [deg] (--loop-angle)
  int min_gap_keyframes = 5;      ///< the newest keyframes this many are odometry, not loops [-] (--loop-gap)
  int candidates = 3;             ///< candidates tried per keyframe, the nearest first [-]
  int min_inliers = 20;           ///< RANSAC inliers of a loop edge [-] (--loop-min-inliers)
  /// A loop edge may move the camera at most this far from its odometry pose
  /// relative to the old keyframe [m] (--loop-max-correction)
  double max_correction_m = 1.0;
  /// The dense verification may move the features' estimate at most this far [m]
  double max_refinement_m = 0.1;
  double odometry_sigma_m = 0.005;   ///< std. dev. of a registered frame-to-frame motion [m]
  double odometry_sigma_rad = 0.005; ///< ... of its rotation [rad]
  double loop_sigma_m = 0.02;        ///< std. dev. of a loop edge's translation [m]
  double loop_sigma_rad = 0.02;      ///< ... of its rotation [rad]
};

/// Throws UsageError naming the flag.
void Validate(const LoopClosureConfig& config);

/// A verified loop: the pose of frame `to` in the frame of keyframe `from`.
struct LoopEdge {
  int from = 0, to = 0;  ///< frame indices (rows of the run), from < to
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();
  int inliers = 0;       ///< RANSAC inliers
  double rmse_m = 0;     ///< their 3D RMSE [m]
};

struct LoopClosureReport {
  int loops = 0;                 ///< loop edges in the graph
  bool optimized = false;        ///< the poses were optimized (at least one loop)
  bool converged = false;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  double max_correction_m = 0;   ///< largest move of a camera by the optimization [m]
  double elapsed_ms = 0;
};

/// Optimizes rows' poses (T_W_C, in run order) over odometry and loop
/// edges and marks the moved rows `optimized`; rows stay as they are without
/// loops. Frame 0 stays fixed.
LoopClosureReport CloseLoops(std::vector<FrameRegistration>& rows, const std::vector<LoopEdge>& loops,
                             const LoopClosureConfig& config);

}  // namespace semap
