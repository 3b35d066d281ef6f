// Pose-graph optimisation for loop closure: poses T_W_C adjusted so relative-pose
// measurements (odometry and loop edges) agree in the least-squares sense. An edge's
// T_from_to maps points of `to` into `from`; pose 0 is held fixed. Whitened residual:
// [R_from^T (t_to - t_from) - t_meas] / sigma_t and 2 vec(q_meas^-1 q_from^-1 q_to) / sigma_r.
#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace semap {

/// A relative-pose measurement between poses `from` and `to`.
struct PoseGraphEdge {
  int from = 0, to = 0;                                         ///< pose indices
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();  ///< measured pose of `to` in `from`'s frame
  double sigma_translation_m = 0.01;                            ///< std. dev. of the translation [m]
  double sigma_rotation_rad = 0.01;                             ///< std. dev. of the rotation [rad]
  bool loop = false;                                            ///< a loop edge (robust loss) vs. odometry
};

struct PoseGraphConfig {
  int max_iterations = 100;           ///< Levenberg-Marquardt iterations [-]
  double loop_huber = 1.0;            ///< Huber threshold of loop edges' whitened residual norm [sigma]; 0 = none
  int threads = 1;                    ///< Ceres threads [-]
  double function_tolerance = 1e-10;  ///< converged when a step changes the cost by less than this fraction [-]
};

/// Throws UsageError naming the field.
void Validate(const PoseGraphConfig& config);

struct PoseGraphResult {
  std::vector<Eigen::Isometry3d> T_W_C;  ///< optimized poses (pose 0 unchanged)
  bool converged = false;                ///< Ceres reported convergence
  int iterations = 0;                    ///< Levenberg-Marquardt steps, accepted or not [-]
  /// Ceres cost: half the sum of squared whitened residuals (through the Huber loss on loop edges) [-]
  double initial_cost = 0, final_cost = 0;
};

/// Optimizes poses (initial values initial_T_W_C) over the edges; pose 0 held
/// fixed. A pose no edge touches keeps its initial value; a group of poses not
/// connected to pose 0 is anchored only by the solver's damping.
/// Throws Error (semap/base/error.hpp) on an edge index out of range or
/// from == to, a non-finite measurement or initial pose, or a non-finite or
/// non-positive sigma; UsageError on an invalid config.
/// Empty input -> empty result, converged = true. No edges -> poses unchanged.
PoseGraphResult OptimizePoseGraph(const std::vector<Eigen::Isometry3d>& initial_T_W_C,
                                  const std::vector<PoseGraphEdge>& edges, const PoseGraphConfig& config = {});

}  // namespace semap
