// Registration of RGB-D frames into one world frame W (frame-to-model
// odometry). A Tracker keeps a local model of the recent map (LocalModel: the
// last frames' surfaces in a voxel map) and registers each new depth frame
// against it, starting from an external prior or a constant-velocity guess.
// Methods: semap's projective point-to-plane ICP (default, projective_icp.hpp)
// and PCL's point-to-point ICP, point-to-plane ICP and GICP (baselines).
// Every frame yields a FrameRegistration row with its figures; a frame that
// fails the thresholds keeps the motion prior and is flagged, never NaN.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "semap/io/camera.hpp"
#include "semap/registration/depth_filter.hpp"

namespace semap {

enum class IcpMethod { kPointToPoint, kPointToPlane, kGicp, kProjective };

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
  /// Projective: weight of the photometric term against the previous
  /// registered frame's image, when frames have colour: an intensity
  /// difference of 1 counts as a residual of this length; 0 = depth only
  /// [m] (--photometric-scale)
  double photometric_scale_m = 0.0;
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
  double max_prior_deviation_m = 0.3;  ///< result may differ from the prior by at most [m] (--max-prior-deviation)
  double max_prior_deviation_deg = 30; ///< ... and [deg] (--max-prior-deviation-deg)
  int reseed_after_failures = 5;       ///< restart the local model after so many failures in a row [frames]
  /// Pose of the first frame (default: identity, or the prior if one is given).
  std::optional<Eigen::Isometry3d> initial_T_W_C;
};

/// Throws UsageError naming the flag of the first invalid field.
void Validate(const RegistrationConfig& config);

/// One frame's registration: one row of registration.csv.
struct FrameRegistration {
  double timestamp = 0.0;                                   ///< [s]
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();  ///< camera to world (the prior on failure)
  bool converged = false;    ///< the method reported convergence
  bool fallback = false;     ///< the pose is the motion prior, not a registration result
  int iterations = 0;        ///< [-]
  double inlier_ratio = 0;   ///< associated / valid source points [-]
  double rmse_m = 0;         ///< point-to-plane RMSE of the inliers [m]
  double conditioning = 0;   ///< lambda_min/lambda_max of the normal equations [-]
  double elapsed_ms = 0;     ///< wall-clock time of Track() for this frame [ms]
  double cpu_ms = 0;         ///< CPU time of the calling thread in Track() [ms], of which:
  double preprocess_ms = 0;  ///<   depth to metres, halving, filter, point pyramid [ms]
  double model_ms = 0;       ///<   rendering / exporting the local model [ms]
  double align_ms = 0;       ///<   the registration itself [ms]
  double update_ms = 0;      ///<   integrating the frame into the local model [ms]
  int model_voxels = 0;      ///< active voxels of the local model after the update
  int valid_depth_pixels = 0;
  std::string failure;       ///< "" if ok, otherwise why the frame fell back
};

/// Frame-to-model odometry. Not thread-safe; call Track once per frame in order.
class Tracker {
 public:
  /// Validates both arguments (throws UsageError).
  Tracker(const Intrinsics& intrinsics, const RegistrationConfig& config);
  ~Tracker();
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  /// depth: CV_16UC1 raw sensor units of the intrinsics' size (empty = no
  /// depth). prior_T_W_C: an external odometry guess in this tracker's world
  /// frame; otherwise the constant-velocity prediction is used. color:
  /// CV_8UC3 BGR (or CV_8UC1 grey) registered to the depth image, for the
  /// photometric term (empty = none). The first frame defines the world frame
  /// (initial_T_W_C, else the prior, else identity). Throws Error on a depth
  /// or colour image of the wrong type or size.
  FrameRegistration Track(double timestamp, const cv::Mat& depth,
                          const std::optional<Eigen::Isometry3d>& prior_T_W_C = std::nullopt,
                          const cv::Mat& color = cv::Mat());

  const RegistrationConfig& config() const;
  /// Voxels of the local model currently active.
  size_t ModelSize() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Writes the rows as CSV (header: timestamp,tx,ty,tz,qx,qy,qz,qw,converged,
/// fallback,iterations,inlier_ratio,rmse_m,conditioning,elapsed_ms,
/// valid_depth_pixels,failure) atomically. Throws Error with the path.
void WriteRegistrationCsv(const std::string& path, const std::vector<FrameRegistration>& rows);

}  // namespace semap
