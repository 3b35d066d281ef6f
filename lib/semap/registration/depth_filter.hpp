// Depth images in metres and an edge-preserving (bilateral) filter for them.
// Metric depth maps are CV_32FC1 with 0 = no reading. The filter averages
// only valid neighbours whose depth is close to the centre pixel's, so it
// smooths sensor noise on surfaces without bleeding across depth edges or
// into holes (Tomasi & Manduchi 1998; used on raw depth by KinectFusion,
// Newcombe et al. 2011, Sec. 3.1).
#pragma once

#include <opencv2/core.hpp>

namespace semap {

struct DepthFilterConfig {
  int radius_px = 2;             ///< window half-size; the window is (2r+1)^2 [px]
  double sigma_space_px = 1.5;   ///< spatial Gaussian sigma [px]
  double sigma_depth_m = 0.01;   ///< range sigma at 1 m; scales with z^2 (Kinect noise) [m]
};

/// Throws UsageError naming the field ("--depth-filter-radius", ...).
void Validate(const DepthFilterConfig& config);

/// Raw 16-bit depth (CV_16UC1, units of 1/depth_scale m) to metres
/// (CV_32FC1); readings outside [min_depth_m, max_depth_m] become 0.
/// An empty input gives an empty output. Throws Error on another type.
cv::Mat DepthToMetres(const cv::Mat& raw, double depth_scale, double min_depth_m, double max_depth_m);

/// Bilateral filter of a metric depth map, averaging inverse depth (linear
/// in the pixel coordinates on a plane, so slanted planes stay unbiased):
/// 1 / out(p) = sum_q w_s w_r / d(q) / sum_q w_s w_r over valid q in the window; w_s Gaussian in pixels, w_r = (1 - x)^4 with
/// x = dz^2 / (3 sigma_r)^2 < 1 (a compact Gaussian), sigma_r = sigma_depth_m * z^2:
/// neighbours beyond 3 sigma_r (across a depth edge) get no weight. Invalid
/// pixels stay 0. Same size as the input.
cv::Mat FilterDepth(const cv::Mat& depth_m, const DepthFilterConfig& config = {});

/// Halves the resolution: each output pixel is the harmonic mean (mean of
/// inverse depth, unbiased on planes) of the valid pixels
/// of its 2x2 block that lie within 3 sigma_r of the block's first valid
/// pixel (KinectFusion's pyramid rule), 0 if none.
cv::Mat HalveDepth(const cv::Mat& depth_m, double sigma_depth_m = 0.01);

/// Number of pixels with a non-zero metric depth.
int CountValidDepth(const cv::Mat& depth_m);

}  // namespace semap
