// Settings of frame registration (RegistrationConfig, one field per
// command-line flag, default and unit on each) and the names of its methods.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "semap/registration/depth_filter.hpp"
#include "semap/registration/features.hpp"
#include "semap/registration/keyframes.hpp"
#include "semap/registration/loop_closure.hpp"

namespace semap {

enum class IcpMethod { kPointToPoint, kPointToPlane, kGicp, kProjective };

/// The photometric term: "auto" (on when colour is registered to depth,
/// color_registration.hpp), "on", "off". Throws UsageError("--photometric").
enum class PhotometricMode { kAuto, kOn, kOff };
PhotometricMode ParsePhotometricMode(const std::string& name);
const char* ToString(PhotometricMode mode);

/// "point-to-point", "point-to-plane", "gicp", "projective"; throws
/// UsageError("--icp", ...) listing the accepted names otherwise.
IcpMethod ParseIcpMethod(const std::string& name);
const char* ToString(IcpMethod method);
std::vector<std::string> IcpMethodNames();

struct RegistrationConfig {
  IcpMethod method = IcpMethod::kProjective;  ///< --icp
  /// Local-model voxel; PCL methods also downsample the frame to it [m] (--icp-voxel)
  double voxel_m = 0.02;
  /// Projective: Gauss-Newton steps at the finest pyramid level; the next
  /// levels get (n+1)/2 and (n+1)/2 - 1 (5 -> 5, 3, 2) [-] (--icp-iterations)
  int max_iterations = 5;
  int pcl_max_iterations = 30;         ///< iterations of the PCL methods [-] (--pcl-iterations)
  double max_correspondence_m = 0.1;   ///< max distance of an associated pair [m] (--max-correspondence)
  double max_normal_angle_deg = 30.0;  ///< projective: max angle of associated normals [deg] (--max-normal-angle)
  double huber_m = 0.003;              ///< projective: Huber threshold of the residual at 1 m [m] (--huber)
  /// Projective: depth noise grows as (z / 1 m)^this; residuals are weighted
  /// by its inverse square; 0 = unweighted [-] (--noise-exponent)
  double noise_exponent = 2.0;
  /// Projective: a photometric term against the previous registered frame's
  /// image where colour is registered to depth (--photometric)
  PhotometricMode photometric = PhotometricMode::kAuto;
  /// ... its weight: an intensity difference of 1 counts as a residual of
  /// this length; 0 = depth only [m] (--photometric-scale)
  double photometric_scale_m = 0.1;
  /// The finest pyramid level has the depth resolution halved this many
  /// times (2: 160x120 of 640x480); the PCL methods take their cloud from
  /// that level too. -1: as often as the level stays at least 160 px wide
  /// (2 at 640x480, 1 at 320x240) [-] (--icp-downsample)
  int finest_halvings = -1;
  int pyramid_levels = 3;              ///< projective: pyramid levels [-] (--pyramid-levels)
  int model_window_frames = 30;        ///< frames a model voxel survives unseen [frames] (--model-window)
  double min_depth_m = 0.1;            ///< nearer depth readings are ignored [m] (--icp-min-depth)
  double max_depth_m = 4.0;            ///< farther depth readings are ignored [m] (--icp-max-depth)
  bool filter_depth = true;            ///< bilateral depth filter before registration (--filter-depth)
  DepthFilterConfig depth_filter;      ///< its parameters
  // Failure thresholds: a frame violating any of them falls back to the prior.
  int min_valid_pixels = 3000;         ///< valid depth pixels at full resolution [px] (--min-valid-pixels)
  double min_inlier_ratio = 0.3;       ///< associated / valid source points [-] (--min-inlier-ratio)
  double max_rmse_m = 0.02;            ///< point-to-plane RMSE of the inliers [m] (--max-rmse)
  double min_conditioning = 2e-3;      ///< lambda_min/lambda_max of the 6x6 normal equations [-] (--min-conditioning)
  /// Projective: directions of the geometric system below min_conditioning
  /// (relative eigenvalue) get no update from geometry; they keep the guess
  /// (features, prior) or follow the photometric term (--degeneracy-aware)
  bool degeneracy_aware = true;
  double max_prior_deviation_m = 0.3;  ///< result may differ from the prior by at most [m] (--max-prior-deviation)
  double max_prior_deviation_deg = 30; ///< ... and [deg] (--max-prior-deviation-deg)
  int reseed_after_failures = 5;       ///< restart the local model after so many failures in a row [frames]
  /// Feature front end (ORB + RANSAC, needs colour): an initial guess of the
  /// dense alignment when the motion prior is doubtful or the dense step
  /// fails, relocalization against keyframes after a failure, and the
  /// keyframes' loop detection (--features)
  bool features = true;
  FeatureConfig feature;               ///< its keypoints, matching and RANSAC
  /// The motion prior is doubtful when the dense step moves the camera this
  /// far from it: the features' guess is tried as well [m] (--doubtful-prior)
  double doubtful_prior_m = 0.03;
  double doubtful_prior_deg = 2.0;     ///< ... or turns it this far [deg] (--doubtful-prior-deg)
  KeyframeConfig keyframes;            ///< when a frame becomes a keyframe
  LoopClosureConfig loop;              ///< loop detection and the pose graph
  /// Pose of the first frame (default: identity, or the prior if one is given).
  std::optional<Eigen::Isometry3d> initial_T_W_C;
};

/// Throws UsageError naming the flag of the first invalid field.
void Validate(const RegistrationConfig& config);

}  // namespace semap
