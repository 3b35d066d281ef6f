// Rendering a SynthScene with a pinhole camera by ray casting against its
// analytic primitives, and the Kinect-like depth sensor model applied to the
// noise-free render. Depth is along the optical axis (the z of the camera
// frame), as in TUM depth images.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <random>

#include "semap/io/camera.hpp"
#include "semap/synth/synth_scene.hpp"

namespace semap {

/// A noise-free view of the scene.
struct RenderedView {
  cv::Mat depth_m;    ///< CV_32FC1 true depth along z_C [m]; 0 where no surface was hit
  cv::Mat color;      ///< CV_8UC3, BGR
  cv::Mat shape;      ///< CV_16UC1: 0 = room shell (walls, floor, ceiling), i + 1 = scene.shapes[i]
  cv::Mat incidence;  ///< CV_32FC1 |cos| of the angle between viewing ray and surface normal
};

/// Object index (into scene.objects) seen at every pixel of `view`, -1 for
/// background (room shell and fixtures). CV_32SC1.
cv::Mat ObjectImage(const SynthScene& scene, const RenderedView& view);

/// Class label (into scene.classes) at every pixel, 0 = background. CV_32SC1.
cv::Mat LabelImage(const SynthScene& scene, const RenderedView& view);

/// Ray casts one view from the camera pose T_W_C. Rows are split over
/// `threads` threads (>= 1).
RenderedView RenderView(const SynthScene& scene, const Intrinsics& intrinsics,
                        const Eigen::Isometry3d& T_W_C, int threads = 2);

/// Kinect v1-like depth sensor (Khoshelham & Elberink 2012; Nguyen et al. 2012).
struct DepthSensorModel {
  double min_range_m = 0.4;          ///< nearer surfaces give no reading [m]
  double max_range_m = 8.0;          ///< farther surfaces give no reading [m]
  double sigma_base_m = 0.0012;      ///< axial noise sigma(z) = base + quad (z - offset)^2 [m]
  double sigma_quad_per_m = 0.0019;  ///< [1/m]
  double sigma_offset_m = 0.4;       ///< [m]
  double noise_correlation_px = 8.0; ///< noise correlation length at 640 px width (scaled) [px]
  double baseline_focal_m_px = 0.075 * 580.0;  ///< projector baseline x focal length [m px]
  double disparity_step_px = 0.125;  ///< disparity quantization (1/8 subpixel) [px]; 0 = none
  double dropout = 0.005;            ///< probability of a random missing reading
  double grazing_cos = 0.15;         ///< below this |cos incidence| no reading
  double weak_cos = 0.3;             ///< between grazing_cos and this, readings drop out gradually
  double edge_jump_m = 0.05;         ///< a neighbour nearer by this (x z) marks an occlusion edge [m/m]
  double edge_dropout = 0.8;         ///< probability of a missing reading behind an occlusion edge
};

/// Throws UsageError naming the field.
void Validate(const DepthSensorModel& model);

/// The sensor's depth image (CV_16UC1, units of 1/depth_scale m, 0 = no
/// reading) for a noise-free view: holes at grazing angles, behind occlusion
/// edges, beyond the range limits and at random; spatially correlated
/// Gaussian axial noise; disparity and unit quantization.
cv::Mat SimulateDepth(const RenderedView& view, const DepthSensorModel& model, double depth_scale,
                      std::mt19937_64& rng);

}  // namespace semap
