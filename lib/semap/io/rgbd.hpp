// Loading one RGB-D frame from disk and turning its depth into a cloud.
// Depth images are 16-bit, in units of 1/depth_scale metres, 0 = no reading.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "semap/io/camera.hpp"
#include "semap/io/sequence.hpp"

namespace semap {

using ColorCloud = pcl::PointCloud<pcl::PointXYZRGB>;

struct RgbdImage {
  double timestamp = 0.0;  ///< [s]
  cv::Mat color;           ///< CV_8UC3, BGR, width x height of the intrinsics
  cv::Mat depth;           ///< CV_16UC1, raw sensor units
};

/// Decodes a frame. Throws InputError naming the file when it is missing or
/// corrupt, when the depth image is not 16-bit single channel, or when either
/// image's size differs from the intrinsics.
RgbdImage LoadRgbd(const FrameEntry& entry, const Intrinsics& intrinsics);

struct BackProjectConfig {
  double min_depth_m = 0.1;  ///< nearer readings are dropped [m]
  double max_depth_m = 8.0;  ///< farther readings are dropped [m]
  int stride = 1;            ///< use every stride-th pixel in u and v [px]
};

/// Throws UsageError naming the field.
void Validate(const BackProjectConfig& config);

/// Back-projects valid depth pixels (Escalona et al. Sec. III-A) into the
/// camera frame: z = d / depth_scale, x = (u - cx) z / fx, y = (v - cy) z / fy,
/// with the pixel's color. Zero depth and depth outside [min, max] are skipped.
/// `color` may be empty (points are then white). Result is unorganized.
void BackProject(const cv::Mat& depth, const cv::Mat& color, const Intrinsics& intrinsics,
                 const BackProjectConfig& config, ColorCloud& points_C);

/// A frame's cloud placed in the world, with its bounding boxes in both frames.
struct WorldCloud {
  ColorCloud points_W;
  Eigen::AlignedBox3f bounds_C;  ///< box of the points in the camera frame (empty if no point)
  Eigen::AlignedBox3f bounds_W;  ///< box of the points in the world frame
};

/// BackProject() and the transform T_W_C in one pass over the pixels (the
/// per-frame hot path: no second pass or copy of the cloud).
void BackProjectToWorld(const cv::Mat& depth, const cv::Mat& color, const Intrinsics& intrinsics,
                        const BackProjectConfig& config, const Eigen::Isometry3f& T_W_C, WorldCloud& cloud);

}  // namespace semap
