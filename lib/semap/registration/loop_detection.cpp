#include "semap/registration/loop_detection.hpp"

#include <optional>

namespace semap {

namespace {

// Dense alignment of the frame to the keyframe's points from the features'
// T_K_C (the keyframe's camera as the world): the refined pose when it
// passes the thresholds and stays near the features' estimate.
std::optional<Eigen::Isometry3d> VerifyLoop(const PointPyramid& source_C, const Keyframe& k,
                                            const Eigen::Isometry3d& T_K_C, const LoopCheck& check) {
  if (source_C.empty() || k.points_K.empty()) return std::nullopt;
  ProjectiveIcpConfig dense = check.dense;
  dense.photometric_scale_m = 0;
  dense.iterations = {10, 5, 5};
  const ProjectiveIcpResult r = AlignProjective(source_C, k.points_K, Eigen::Isometry3d::Identity(), T_K_C, dense);
  const Eigen::Isometry3d d = T_K_C.inverse() * r.T_W_C;
  if (!r.converged || r.inlier_ratio < check.min_inlier_ratio || r.rmse_m > check.max_rmse_m ||
      d.translation().norm() > check.loop.max_refinement_m) {
    return std::nullopt;
  }
  return r.T_W_C;
}

}  // namespace

PointPyramid CoarseLevels(const PointPyramid& points_C) {
  return points_C.size() > 1 ? PointPyramid(points_C.begin() + 1, points_C.end()) : points_C;
}

std::vector<LoopEdge> FindLoops(const KeyframeMap& keyframes, int frame, const Eigen::Isometry3d& T_W_C,
                                const FrameFeatures& features, const PointPyramid& points_C, const LoopCheck& check) {
  std::vector<LoopEdge> loops;
  const LoopClosureConfig& c = check.loop;
  const PointPyramid source_C = CoarseLevels(points_C);
  for (const Keyframe* k : keyframes.Near(T_W_C, c.search_radius_m, c.max_angle_deg, c.min_gap_keyframes,
                                          c.candidates)) {
    const RigidEstimate e = EstimateMotion(k->features, features, check.feature);
    if (!e.ok || e.inliers < c.min_inliers) continue;
    // A loop corrects drift, it does not teleport the camera (aliasing
    // between similar places).
    const Eigen::Isometry3d odometry_K_C = k->T_W_K.inverse() * T_W_C;
    if ((odometry_K_C.inverse() * e.T_A_B).translation().norm() > c.max_correction_m) continue;
    const std::optional<Eigen::Isometry3d> T_K_C = VerifyLoop(source_C, *k, e.T_A_B, check);
    if (T_K_C) loops.push_back({k->frame, frame, *T_K_C, e.inliers, e.rmse_m});
  }
  return loops;
}

}  // namespace semap
