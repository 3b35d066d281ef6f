#include "semap/registration/registration_settings.hpp"

namespace semap {

SettingTable Settings(DepthFilterConfig& c) {
  return {
      Integer("depth-filter-radius", &c.radius_px, "px", "its window half-size", "[0, 10]"),
      Real("depth-filter-sigma-space", &c.sigma_space_px, "px", "its spatial sigma", "> 0"),
      Real("depth-filter-sigma-depth", &c.sigma_depth_m, "m", "its range sigma at 1 m, scaled by z^2", "> 0"),
  };
}

SettingTable Settings(RegistrationConfig& c) {
  SettingTable table = {
      Choice("icp", &c.method, ParseIcpMethod, ToString,
             "projective (semap's, default), point-to-point, point-to-plane, gicp (PCL)"),
      Real("icp-voxel", &c.voxel_m, "m", "voxel of the local model and of the PCL methods' clouds", "> 0"),
      Integer("icp-iterations", &c.max_iterations, "", "Gauss-Newton steps at the finest level (projective)",
              "[1, 1000]"),
      Integer("icp-downsample", &c.finest_halvings, "",
              "halvings of the depth image for the finest ICP level (-1: keep it >= 160 px wide)", "[-1, 3]"),
      Real("max-correspondence", &c.max_correspondence_m, "m", "max distance of an associated pair", "> 0"),
      Real("icp-max-depth", &c.max_depth_m, "m", "depth used for registration up to", "> 0"),
      Real("min-inlier-ratio", &c.min_inlier_ratio, "", "registration fails below this inlier share", "[0, 1]"),
      Real("max-rmse", &c.max_rmse_m, "m", "registration fails above this RMSE", "> 0"),
      Boolean("filter-depth", &c.filter_depth, "edge-preserving depth filter before registration (true/false)"),
  };
  Append(table, Settings(c.depth_filter));
  Append(table, {
      Real("icp-min-depth", &c.min_depth_m, "m", "depth used for registration from", ">= 0"),
      Integer("pyramid-levels", &c.pyramid_levels, "", "image pyramid levels (projective)", "[1, 5]"),
      Real("huber", &c.huber_m, "m", "Huber threshold of the point-to-plane residual at 1 m depth (projective)",
           "> 0"),
      Real("noise-exponent", &c.noise_exponent, "",
           "projective: depth noise grows as z^this; residuals are weighted by its inverse square; 0 = unweighted",
           "[0, 4]"),
      Choice("photometric", &c.photometric, ParsePhotometricMode, ToString,
             "projective: a photometric term against the previous frame's image: auto (on where colour is "
             "registered to depth, checked on the sequence), on, off"),
      Real("photometric-scale", &c.photometric_scale_m, "m",
           "weight of the photometric term: an intensity step of 1 counts as this residual; 0 = depth only",
           ">= 0"),
      Real("max-normal-angle", &c.max_normal_angle_deg, "deg", "max angle between associated normals (projective)",
           "(0, 180]"),
      Integer("pcl-iterations", &c.pcl_max_iterations, "", "iterations of the PCL methods", "[1, 1000]"),
      Integer("model-window", &c.model_window_frames, "frames", "frames a local-model voxel survives unseen", ">= 1"),
      Integer("min-valid-pixels", &c.min_valid_pixels, "px", "registration fails with fewer valid depth pixels",
              ">= 0"),
      Real("min-conditioning", &c.min_conditioning, "",
           "registration fails below this lambda_min/lambda_max of the normal equations (degenerate geometry)",
           "[0, 1)"),
      Real("max-prior-deviation", &c.max_prior_deviation_m, "m", "registration fails if it moves farther from the prior",
           "> 0"),
      Real("max-prior-deviation-deg", &c.max_prior_deviation_deg, "deg", "... or turns farther from it", "> 0"),
      Integer("reseed-after-failures", &c.reseed_after_failures, "frames",
              "restart the local model after this many failed frames in a row", ">= 1"),
      Boolean("degeneracy-aware", &c.degeneracy_aware,
              "projective: directions geometry leaves unconstrained (relative eigenvalue below --min-conditioning) "
              "keep the initial guess or follow the photometric term (true/false)"),
      Boolean("features", &c.features,
              "ORB features + RANSAC: the initial guess when the motion prior is doubtful or the dense step fails, "
              "relocalization, loop detection (true/false; needs colour)"),
      Integer("feature-count", &c.feature.max_features, "", "ORB keypoints per frame", "[10, 100000]"),
      Integer("feature-min-inliers", &c.feature.min_inliers, "", "RANSAC inliers a feature guess needs", ">= 3"),
      Real("feature-inlier", &c.feature.inlier_m, "m", "RANSAC inlier distance at 1 m depth (grows as z^2)",
           "(0, 1)"),
      Real("doubtful-prior", &c.doubtful_prior_m, "m",
           "the features' guess is tried when the dense step moves this far from the motion prior", "> 0"),
      Real("doubtful-prior-deg", &c.doubtful_prior_deg, "deg", "... or turns this far from it", "> 0"),
      Real("keyframe-distance", &c.keyframes.distance_m, "m", "a frame this far from the last keyframe becomes one",
           "> 0"),
      Real("keyframe-angle", &c.keyframes.angle_deg, "deg", "... or turned this far from it", "(0, 180]"),
      Boolean("loop-closure", &c.loop.enabled,
              "loop edges between keyframes and a pose graph over the whole run; the map is built from the "
              "optimized poses (on/off)"),
      Real("loop-radius", &c.loop.search_radius_m, "m", "keyframes this close are loop candidates", "> 0"),
      Real("loop-angle", &c.loop.max_angle_deg, "deg", "... if their optical axes are within this angle", "(0, 180]"),
      Integer("loop-gap", &c.loop.min_gap_keyframes, "", "the newest keyframes this many are not loop candidates",
              ">= 1"),
      Integer("loop-min-inliers", &c.loop.min_inliers, "", "RANSAC inliers a loop edge needs", ">= 6"),
      Real("loop-max-correction", &c.loop.max_correction_m, "m",
           "a loop edge may move the camera at most this far from its odometry", "> 0"),
  });
  return table;
}

}  // namespace semap
