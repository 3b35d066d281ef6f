// Loop detection at a new keyframe: the older keyframes near its pose (not
// the newest few) are matched by features (RANSAC), the estimate is checked
// against the odometry and then verified and refined by the dense alignment
// of the two frames' coarse point maps. The result is loop edges for
// CloseLoops (loop_closure.hpp).
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "semap/registration/features.hpp"
#include "semap/registration/keyframes.hpp"
#include "semap/registration/loop_closure.hpp"
#include "semap/registration/point_map.hpp"
#include "semap/registration/projective_icp.hpp"

namespace semap {

/// What a loop edge must pass.
struct LoopCheck {
  LoopClosureConfig loop;
  FeatureConfig feature;
  ProjectiveIcpConfig dense;       ///< the verification's alignment (its photometric term is ignored)
  double min_inlier_ratio = 0.3;   ///< of the dense verification [-]
  double max_rmse_m = 0.02;        ///< ... [m]
};

/// The points kept with a keyframe and used by the verification: every level
/// of the frame's pyramid but the finest.
PointPyramid CoarseLevels(const PointPyramid& points_C);

/// Loop edges from older keyframes to the frame `frame` at T_W_C (odometry),
/// with its features and point pyramid (camera frame).
std::vector<LoopEdge> FindLoops(const KeyframeMap& keyframes, int frame, const Eigen::Isometry3d& T_W_C,
                                const FrameFeatures& features, const PointPyramid& points_C, const LoopCheck& check);

}  // namespace semap
