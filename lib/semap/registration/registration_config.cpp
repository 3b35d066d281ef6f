#include "semap/registration/registration_config.hpp"

#include <cmath>

#include "semap/base/error.hpp"

namespace semap {

namespace {

struct MethodName {
  IcpMethod method;
  const char* name;
};
constexpr MethodName kMethods[] = {{IcpMethod::kPointToPoint, "point-to-point"},
                                   {IcpMethod::kPointToPlane, "point-to-plane"},
                                   {IcpMethod::kGicp, "gicp"},
                                   {IcpMethod::kProjective, "projective"}};

}  // namespace

IcpMethod ParseIcpMethod(const std::string& name) {
  for (const auto& m : kMethods) {
    if (name == m.name) return m.method;
  }
  throw UsageError("--icp", "unknown method '" + name +
                                "' (expected point-to-point, point-to-plane, gicp or projective)");
}

const char* ToString(IcpMethod method) {
  for (const auto& m : kMethods) {
    if (m.method == method) return m.name;
  }
  return "unknown";
}

std::vector<std::string> IcpMethodNames() {
  std::vector<std::string> names;
  for (const auto& m : kMethods) names.push_back(m.name);
  return names;
}

void Validate(const RegistrationConfig& c) {
  const auto positive = [](double x) { return x > 0 && std::isfinite(x); };
  if (!positive(c.voxel_m)) throw UsageError("--icp-voxel", "must be > 0 m");
  if (c.max_iterations < 1 || c.max_iterations > 1000) throw UsageError("--icp-iterations", "must be in [1, 1000]");
  if (c.pcl_max_iterations < 1 || c.pcl_max_iterations > 1000) {
    throw UsageError("--pcl-iterations", "must be in [1, 1000]");
  }
  if (!positive(c.max_correspondence_m)) throw UsageError("--max-correspondence", "must be > 0 m");
  if (!(c.max_normal_angle_deg > 0 && c.max_normal_angle_deg <= 180)) {
    throw UsageError("--max-normal-angle", "must be in (0, 180] deg");
  }
  if (!positive(c.huber_m)) throw UsageError("--huber", "must be > 0 m");
  if (!(c.noise_exponent >= 0 && c.noise_exponent <= 4)) throw UsageError("--noise-exponent", "must be in [0, 4]");
  if (!(c.photometric_scale_m >= 0) || !std::isfinite(c.photometric_scale_m)) {
    throw UsageError("--photometric-scale", "must be >= 0 m");
  }
  if (c.finest_halvings < -1 || c.finest_halvings > 3) {
    throw UsageError("--icp-downsample", "must be in [0, 3], or -1 for automatic");
  }
  if (c.pyramid_levels < 1 || c.pyramid_levels > 5) throw UsageError("--pyramid-levels", "must be in [1, 5]");
  if (c.model_window_frames < 1) throw UsageError("--model-window", "must be at least 1 frame");
  if (!(c.min_depth_m >= 0) || !std::isfinite(c.min_depth_m)) throw UsageError("--icp-min-depth", "must be >= 0 m");
  if (!(c.max_depth_m > c.min_depth_m) || !std::isfinite(c.max_depth_m)) {
    throw UsageError("--icp-max-depth", "must be finite and greater than --icp-min-depth");
  }
  Validate(c.depth_filter);
  if (c.min_valid_pixels < 0) throw UsageError("--min-valid-pixels", "must be >= 0");
  if (!(c.min_inlier_ratio >= 0 && c.min_inlier_ratio <= 1)) throw UsageError("--min-inlier-ratio", "must be in [0, 1]");
  if (!positive(c.max_rmse_m)) throw UsageError("--max-rmse", "must be > 0 m");
  if (!(c.min_conditioning >= 0 && c.min_conditioning < 1)) throw UsageError("--min-conditioning", "must be in [0, 1)");
  if (!positive(c.max_prior_deviation_m)) throw UsageError("--max-prior-deviation", "must be > 0 m");
  if (!positive(c.max_prior_deviation_deg)) throw UsageError("--max-prior-deviation-deg", "must be > 0 deg");
  if (c.reseed_after_failures < 1) throw UsageError("--reseed-after-failures", "must be at least 1");
}

}  // namespace semap
