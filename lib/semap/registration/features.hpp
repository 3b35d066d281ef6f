// The feature front end of registration: ORB keypoints (OpenCV) of a frame's
// grey image, lifted to 3D with its depth, matched between two frames
// (Hamming distance, Lowe's ratio test, mutual best), and a rigid motion
// estimated from the 3D-3D matches by RANSAC over Umeyama's closed form
// (Eigen). It gives registration an initial guess that does not depend on a
// motion prior: large motion, relocalization and loop closure. Frames: A and
// B the two cameras; T_A_B maps B's points into A.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "semap/io/camera.hpp"

namespace semap {

struct FeatureConfig {
  int max_features = 500;         ///< ORB keypoints per frame [-]
  int pyramid_levels = 4;         ///< ORB scale levels (factor 1.2) [-]
  /// FAST corner threshold: intensity step around a corner, of 255 [-]
  /// (OpenCV's default 20 finds few corners on smooth indoor walls)
  int fast_threshold = 7;
  double max_ratio = 0.8;         ///< best / second-best Hamming distance of a match [-]
  double inlier_m = 0.03;         ///< RANSAC: max 3D distance of an inlier at 1 m; grows as z^2 [m]
  int ransac_iterations = 300;    ///< RANSAC hypotheses [-]
  int min_inliers = 20;           ///< fewer inliers: no estimate [-]
  double min_inlier_ratio = 0.25; ///< inliers / matches below this: no estimate [-]
  /// Depth noise sigma at 1 m, growing as z^2, of the refinement's depth
  /// term (filtered structured-light depth; Nguyen et al. 2012 give 1.9 mm
  /// raw) [m]. The depth term fixes what bearings alone leave nearly free:
  /// before a flat wall a sideways step looks like a turn.
  double depth_sigma_m = 0.0015;
};

/// Throws UsageError naming the flag of the first invalid field.
void Validate(const FeatureConfig& config);

/// Keypoints with a valid depth: pixel, 3D point in the camera frame C,
/// ORB descriptor (one row each of `descriptors`, CV_8U); and the grey image
/// and depth they are on, for the sub-pixel refinement of EstimateMotion (a keyframe
/// drops it to save memory: its estimates are not refined).
struct FrameFeatures {
  std::vector<cv::Point2f> pixels;       ///< [px] of the grey image
  std::vector<Eigen::Vector3f> points_C; ///< [m]
  cv::Mat descriptors;
  cv::Mat grey;                          ///< CV_8UC1, shares the caller's buffer when it was grey
  cv::Mat depth_m;                       ///< the caller's depth (shared buffer)
  Intrinsics intrinsics;

  size_t size() const { return points_C.size(); }
  bool empty() const { return points_C.empty(); }
};

/// ORB on `grey` (CV_8UC1 or CV_8UC3 BGR, the intrinsics' size); each
/// keypoint takes the depth at its pixel of `depth_m` (CV_32FC1 [m], 0 =
/// invalid, the intrinsics' size or half of it: then read at u/2, v/2) and is
/// dropped without one. Empty images give no features.
FrameFeatures ExtractFeatures(const cv::Mat& grey, const cv::Mat& depth_m, const Intrinsics& intrinsics,
                              const FeatureConfig& config = {});

/// A rigid motion from matched features.
struct RigidEstimate {
  bool ok = false;        ///< enough inliers (config.min_inliers, min_inlier_ratio)
  Eigen::Isometry3d T_A_B = Eigen::Isometry3d::Identity();
  int matches = 0;        ///< matches that passed the ratio and mutual tests
  int inliers = 0;        ///< RANSAC inliers of the final estimate
  double rmse_m = 0;      ///< 3D RMSE of the RANSAC inliers [m]
  int refined = 0;        ///< tracks in the sub-pixel refinement (EstimateMotion; 0: not refined) [-]
};

/// RANSAC over 3-point samples and Umeyama's least-squares fit (no scale),
/// refitted on the inliers. points_A[i] and points_B[i] are one match.
/// Deterministic (fixed seed). Throws Error on arrays of different sizes.
RigidEstimate EstimateRigidRansac(const std::vector<Eigen::Vector3f>& points_A,
                                  const std::vector<Eigen::Vector3f>& points_B, const FeatureConfig& config = {});

/// Matches B's features to A's and estimates T_A_B: RANSAC on the 3D
/// matches, then, when both keep their grey image, a sub-pixel refinement.
/// ORB keypoints are only as exact as their pyramid level (about 1 px), which
/// leaves the RANSAC estimate 1-3.5 cm and up to 0.7 degrees off at 2-3 m.
/// The refinement tracks each inlier's A pixel into B with pyramidal
/// Lucas-Kanade (OpenCV), starting from its matched B keypoint, keeps the
/// tracks that come back to their start (forward-backward check), and
/// minimizes the reprojection error of A's 3D points at the tracked B pixels
/// (Ceres, Huber loss): within 5 mm / 0.3 degrees on the pairs of
/// tests/test_features.cpp.
RigidEstimate EstimateMotion(const FrameFeatures& a, const FrameFeatures& b, const FeatureConfig& config = {});

}  // namespace semap
