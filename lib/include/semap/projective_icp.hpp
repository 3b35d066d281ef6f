// semap's fast registration of organized RGB-D frames: projective data
// association on the image grid, point-to-plane error, coarse-to-fine image
// pyramid, Gauss-Newton on the 6x6 normal equations (the KinectFusion recipe,
// Newcombe et al. ISMAR 2011, Sec. 3.5; point-to-plane: Chen & Medioni 1992,
// linearised as in Low 2004). Point maps hold one 3D point and unit normal per
// pixel; a zero normal marks an invalid pixel. Frames: C camera, W world, V
// the view a target map was rendered from.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "semap/camera.hpp"

namespace semap {

/// One pyramid level: points and normals per pixel, row-major.
struct PointMap {
  int width = 0;
  int height = 0;
  float fx = 0, fy = 0, cx = 0, cy = 0;  ///< intrinsics of this level [px]
  std::vector<Eigen::Vector3f> points;   ///< [m], frame stated by the owner
  std::vector<Eigen::Vector3f> normals;  ///< unit, facing the camera; zero = invalid

  bool Valid(int i) const { return normals[i].squaredNorm() > 0.0f; }
  int CountValid() const;
};

/// Level 0 is the finest; level l+1 has half the resolution of level l.
using PointPyramid = std::vector<PointMap>;

/// Intrinsics of an image halved by 2x2 blocks (pixel centres: u' = (u - 0.5) / 2).
Intrinsics HalvedIntrinsics(const Intrinsics& intrinsics);

/// Point maps in the camera frame from a metric depth map (CV_32FC1, 0 =
/// invalid) whose size matches `intrinsics`; coarser levels by HalveDepth.
/// Normals from central differences of the 4 neighbours; a pixel whose
/// neighbours are missing or differ by more than max_depth_jump * z in depth
/// (a depth edge) is invalid.
PointPyramid BuildPointPyramid(const cv::Mat& depth_m, const Intrinsics& intrinsics, int levels,
                               double max_depth_jump = 0.05);

/// Applies T to every point and normal of every level (e.g. T_W_C: C -> W).
void TransformPyramid(const Eigen::Isometry3d& T, PointPyramid& pyramid);

struct ProjectiveIcpConfig {
  /// Gauss-Newton iterations per level, finest level first (KinectFusion: 10, 5, 4).
  std::vector<int> iterations = {10, 5, 4};
  double max_correspondence_m = 0.1;    ///< maximum point distance of an association [m]
  double max_normal_angle_deg = 30.0;   ///< maximum angle between associated normals [deg]
  double huber_m = 0.003;               ///< Huber threshold on the point-to-plane residual [m]
  double min_update_m = 5e-5;           ///< a level stops when the update is below this... [m]
  double min_update_rad = 5e-5;         ///< ... and this [rad]
  double damping = 1e-6;                ///< Levenberg damping, relative to trace(J^T J)/6 [-]
};

/// Throws UsageError naming the field.
void Validate(const ProjectiveIcpConfig& config);

struct ProjectiveIcpResult {
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();  ///< estimated camera-to-world
  bool converged = false;    ///< the finest level's last update was below min_update
  int iterations = 0;        ///< Gauss-Newton steps over all levels
  int valid_source = 0;      ///< valid source pixels at level 0
  // Figures of the final linearisation at level 0 (when converged, the pose
  // before the last update, which was below min_update).
  int inliers = 0;           ///< associated source pixels at level 0
  double inlier_ratio = 0;   ///< inliers / valid_source [-]
  double rmse_m = 0;         ///< point-to-plane RMSE of the inliers [m]
  /// lambda_min / lambda_max of J^T J at the final pose with rotation scaled
  /// by the mean inlier range (dimensionless, 0 = degenerate: a plane has 3
  /// unconstrained directions).
  double conditioning = 0;
};

/// Registers source_C (camera frame) to target_W (world-frame points and
/// normals rendered from the view T_W_V, same layout per level) starting at
/// init_T_W_C. Levels used: min(source, target, iterations) sizes.
/// Returns converged = false (and the best pose so far) when too few pixels
/// associate to constrain 6 DoF.
ProjectiveIcpResult AlignProjective(const PointPyramid& source_C, const PointPyramid& target_W,
                                    const Eigen::Isometry3d& T_W_V,
                                    const Eigen::Isometry3d& init_T_W_C,
                                    const ProjectiveIcpConfig& config = {});

}  // namespace semap
