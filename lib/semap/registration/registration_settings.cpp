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
      Real("photometric-scale", &c.photometric_scale_m, "m",
           "projective: weight of the photometric term against the previous frame's image: an intensity step "
           "of 1 counts as this residual; 0 = depth only",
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
  });
  return table;
}

}  // namespace semap
