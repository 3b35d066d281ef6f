// Registration of RGB-D frames into one world frame W (frame-to-model
// odometry). A Tracker keeps a local model of the recent map (LocalModel: the
// last frames' surfaces in a voxel map) and registers each new depth frame
// against it, starting from an external prior or a constant-velocity guess.
// Methods: semap's projective point-to-plane ICP (default, projective_icp.hpp)
// and PCL's point-to-point ICP, point-to-plane ICP and GICP (baselines,
// pcl_icp.hpp); settings in registration_config.hpp.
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
#include "semap/registration/registration_config.hpp"
#include "semap/registration/color_registration.hpp"
#include "semap/registration/keyframes.hpp"
#include "semap/registration/loop_closure.hpp"
#include "semap/registration/registration_csv.hpp"  // WriteRegistrationCsv of Track's rows

namespace semap {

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
  /// Where the dense alignment started: "first" (the first frame), "prior"
  /// (the external prior), "constant velocity", "features" (the feature
  /// front end's motion from the last frame or a keyframe), "relocalized"
  /// (features against keyframes after a failure)
  std::string init;
  int feature_inliers = 0;   ///< RANSAC inliers of the feature guess (0 = none used)
  int degenerate_directions = 0;  ///< directions geometry left to the initial guess or colour (0..6)
  double features_ms = 0;    ///<   the feature front end (extraction, matching, RANSAC) [ms]
  bool reseeded = false;     ///< the local model restarted at this frame
  bool keyframe = false;     ///< the frame became a keyframe
  std::vector<int> loops;    ///< frames (indices in the run) of the loop edges closed at this frame
  bool optimized = false;    ///< the pose comes from the loop-closure pose graph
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
  /// The loop edges found so far (keyframe to frame), for CloseLoops.
  const std::vector<LoopEdge>& loops() const;
  /// Keyframes so far.
  size_t KeyframeCount() const;
  /// --photometric auto: the colour check of the first frame with depth and
  /// colour (none before it, or with on/off).
  const std::optional<ColorRegistrationCheck>& photometric_check() const;
  /// The photometric term is in use.
  bool photometric() const;
  /// Voxels of the local model currently active.
  size_t ModelSize() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace semap
