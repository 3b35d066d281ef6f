// Per-pixel pyramids of an organized RGB-D frame, the input of registration:
// point maps (one 3D point and unit normal per pixel; a zero normal marks an
// invalid pixel) and grey-level maps with their gradients. Level 0 is the
// finest; each next level halves the resolution by 2x2 blocks.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "semap/io/camera.hpp"

namespace semap {

/// One pyramid level: points and normals per pixel, row-major.
struct PointMap {
  int width = 0;
  int height = 0;
  float fx = 0, fy = 0, cx = 0, cy = 0;  ///< intrinsics of this level [px]
  std::vector<Eigen::Vector3f> points;   ///< [m], frame stated by the owner
  std::vector<Eigen::Vector3f> normals;  ///< unit, facing the camera; zero = invalid

  bool Valid(int i) const { return normals[i].squaredNorm() > 0.0f; }
  int CountValid() const;
};

/// Level 0 is the finest; level l+1 has half the resolution of level l.
using PointPyramid = std::vector<PointMap>;

/// Intrinsics of an image halved by 2x2 blocks (pixel centres: u' = (u - 0.5) / 2).
Intrinsics HalvedIntrinsics(const Intrinsics& intrinsics);

/// Point maps in the camera frame from a metric depth map (CV_32FC1, 0 =
/// invalid) whose size matches `intrinsics`; coarser levels by HalveDepth.
/// Normals from central differences of the 4 neighbours; a pixel whose
/// neighbours are missing or differ by more than max_depth_jump * z in depth
/// (a depth edge) is invalid.
PointPyramid BuildPointPyramid(const cv::Mat& depth_m, const Intrinsics& intrinsics, int levels,
                               double max_depth_jump = 0.05);

/// Applies T to every point and normal of every level (e.g. T_W_C: C -> W).
void TransformPyramid(const Eigen::Isometry3d& T, PointPyramid& pyramid);

/// One level of a grey image for the photometric term, row-major, the size of
/// the point map level it belongs to: intensity in [0, 1] and its central
/// differences along u and v [1/px] (zero on the border).
struct IntensityMap {
  int width = 0;
  int height = 0;
  std::vector<float> intensity, grad_u, grad_v;
};
using IntensityPyramid = std::vector<IntensityMap>;

/// From a colour (CV_8UC3, BGR) or grey (CV_8UC1) image registered to the
/// depth image: halved `halvings` times by 2x2 means (the pixel geometry of
/// HalvedIntrinsics and HalveDepth) for level 0, then `levels` levels in all.
/// An empty image gives an empty pyramid.
IntensityPyramid BuildIntensityPyramid(const cv::Mat& image, int halvings, int levels);

}  // namespace semap
