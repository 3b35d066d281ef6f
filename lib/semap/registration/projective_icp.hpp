// semap's fast registration of organized RGB-D frames: projective data
// association on the image grid, point-to-plane error, coarse-to-fine image
// pyramid, Gauss-Newton on the 6x6 normal equations (the KinectFusion recipe,
// Newcombe et al. ISMAR 2011, Sec. 3.5; point-to-plane: Chen & Medioni 1992,
// linearised as in Low 2004), optionally with a photometric term against a
// reference frame's image (dense RGB-D odometry: Steinbruecker et al. 2011,
// Kerl et al. 2013), on the pyramids of point_map.hpp. Frames: C camera, W
// world, V the view a target map was rendered from, R the photometric
// reference camera.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "semap/registration/point_map.hpp"

namespace semap {

/// The reference of the photometric term: a frame registered before, with
/// its image, its points in its own camera frame (to reject pixels occluded
/// in it) and its pose. Levels match the source pyramids.
struct PhotometricReference {
  IntensityPyramid intensity;
  PointPyramid points_R;
  Eigen::Isometry3d T_W_R = Eigen::Isometry3d::Identity();
};

struct ProjectiveIcpConfig {
  /// Gauss-Newton iterations per level, finest level first (KinectFusion: 10, 5, 4).
  std::vector<int> iterations = {10, 5, 4};
  double max_correspondence_m = 0.1;    ///< maximum point distance of an association [m]
  double max_normal_angle_deg = 30.0;   ///< maximum angle between associated normals [deg]
  double huber_m = 0.003;               ///< Huber threshold on the point-to-plane residual at 1 m depth [m]
  /// Depth noise grows as (z / 1 m)^noise_exponent (structured light and
  /// stereo: 2, the model of the depth filter): residuals are measured in
  /// that unit for the Huber threshold and weighted by its inverse square
  /// (Nguyen et al. 2012). 0 = every residual counts the same [-]
  double noise_exponent = 2.0;
  /// Photometric term: an intensity difference of 1 (black to white) counts
  /// as a point-to-plane residual of this length, Huber threshold included;
  /// 0 = geometry only [m]
  double photometric_scale_m = 0.0;
  double min_update_m = 5e-5;           ///< a level stops when the update is below this... [m]
  double min_update_rad = 5e-5;         ///< ... and this [rad]
  double damping = 1e-6;                ///< Levenberg damping, relative to trace(J^T J)/6 [-]
  /// Degeneracy-aware step: eigen-directions of the (scaled) geometric system
  /// with lambda below this share of lambda_max get no update from geometry
  /// (they keep the initial guess, or follow the photometric term); 0 = the
  /// plain step in every direction [-]
  double min_eigen_ratio = 2e-3;
};

/// Throws UsageError naming the field.
void Validate(const ProjectiveIcpConfig& config);

struct ProjectiveIcpResult {
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();  ///< estimated camera-to-world
  bool converged = false;    ///< the finest level's last update was below min_update
  int iterations = 0;        ///< Gauss-Newton steps over all levels
  int valid_source = 0;      ///< valid source pixels at level 0
  // Figures of the last linearisation at level 0: the pose before the last
  // update (below min_update when converged).
  int inliers = 0;           ///< associated source pixels at level 0
  double inlier_ratio = 0;   ///< inliers / valid_source [-]
  double rmse_m = 0;         ///< point-to-plane RMSE of the inliers [m]
  /// lambda_min / lambda_max of J^T J at the final pose with rotation scaled
  /// by the mean inlier range (dimensionless, 0 = degenerate: a plane has 3
  /// unconstrained directions).
  double conditioning = 0;
  /// Directions the degeneracy-aware step left to the initial guess or the
  /// photometric term at the finest level's last step (0..6)
  int degenerate_directions = 0;
};

/// Registers source_C (camera frame) to target_W (world-frame points and
/// normals rendered from the view T_W_V, same layout per level) starting at
/// init_T_W_C. Levels used: min(source, target, iterations) sizes.
/// Returns converged = false (and the best pose so far) when too few pixels
/// associate to constrain 6 DoF.
/// With photometric_scale_m > 0, a source intensity pyramid and a reference,
/// each source pixel also adds the difference of its intensity and the
/// reference image's (bilinear) where its point projects into the reference
/// view, unless that pixel of the reference sees another surface. The
/// conditioning is then the larger of the geometric system's and the summed
/// system's; inliers and RMSE stay geometric.
ProjectiveIcpResult AlignProjective(const PointPyramid& source_C, const PointPyramid& target_W,
                                    const Eigen::Isometry3d& T_W_V,
                                    const Eigen::Isometry3d& init_T_W_C,
                                    const ProjectiveIcpConfig& config = {},
                                    const IntensityPyramid* source_intensity = nullptr,
                                    const PhotometricReference* reference = nullptr);

}  // namespace semap
