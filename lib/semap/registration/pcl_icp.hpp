// PCL's registration methods as the tracker's baselines: point-to-point ICP,
// point-to-plane ICP and GICP of one point-map level (camera frame C) against
// the local model (world frame W). PCL's headers stay in pcl_icp.cpp. The
// figures are computed one way for every method, as for AlignProjective: a
// source point is an inlier when its nearest model point lies within
// max_correspondence_m; RMSE and conditioning are point-to-plane with the
// model normal.
#pragma once

#include <Eigen/Geometry>

#include "semap/registration/local_model.hpp"
#include "semap/registration/point_map.hpp"
#include "semap/registration/registration_config.hpp"

namespace semap {

struct PclIcpResult {
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();  ///< estimated camera-to-world
  bool converged = false;   ///< PCL's hasConverged()
  int iterations = 0;       ///< [-]
  double inlier_ratio = 0;  ///< inliers / source points after downsampling [-]
  double rmse_m = 0;        ///< point-to-plane RMSE of the inliers [m]
  double conditioning = 0;  ///< lambda_min/lambda_max of J^T J, rotation scaled by the mean range [-]
};

/// Registers the valid pixels of source_level_C (point-to-point: its interior
/// pixels only), downsampled to config.voxel_m, to the model's surfaces seen
/// by `frame`, starting at init_T_W_C, with config.pcl_max_iterations and
/// config.max_correspondence_m. `method` is one of the three PCL methods.
/// Fewer than 10 source or model points, or a non-finite result: init_T_W_C,
/// converged = false.
PclIcpResult AlignPcl(IcpMethod method, const PointMap& source_level_C, const LocalModel& model, int frame,
                      const Eigen::Isometry3d& init_T_W_C, const RegistrationConfig& config);

}  // namespace semap
