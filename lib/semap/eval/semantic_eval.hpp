// Semantic evaluation of a labeled map against labeled ground-truth points.
// Per ground-truth class (background, i.e. gt class 0, excluded), predicted
// and ground-truth points of that class are voxelized at the tolerance;
// a voxel counts as matched when a voxel of the other set lies in its 3x3x3
// neighbourhood. Classes are matched between the two class lists by name.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <string>
#include <vector>

namespace semap {

struct ClassScore {
  std::string name;
  size_t predicted_voxels = 0;  ///< occupied voxels of the prediction for this class
  size_t gt_voxels = 0;         ///< occupied voxels of the ground truth for this class
  double precision = 0.0;       ///< matched predicted voxels / predicted voxels (0 if none)
  double recall = 0.0;          ///< matched gt voxels / gt voxels (0 if none)
  double iou = 0.0;             ///< P R / (P + R - P R); 0 when P = R = 0
};

struct SemanticScores {
  double tolerance_m = 0.0;
  std::vector<ClassScore> classes;  ///< ground-truth classes in gt order, background excluded
  double mean_iou = 0.0;            ///< mean IoU over classes with gt_voxels > 0 (0 if none)
  int scored_classes = 0;           ///< classes that enter the mean
  std::vector<std::string> unmatched_predicted;  ///< predicted class names absent from gt
  size_t ignored_points = 0;  ///< non-finite points or labels outside the class lists
};

/// Scores `pred` (label = index into pred_classes) against `gt` (label =
/// index into gt_classes, 0 = background). A predicted point may appear
/// several times with different labels. Throws UsageError("--tolerance")
/// unless tolerance_m > 0.
SemanticScores EvaluateSemantic(const pcl::PointCloud<pcl::PointXYZL>& pred,
                                const std::vector<std::string>& pred_classes,
                                const pcl::PointCloud<pcl::PointXYZL>& gt,
                                const std::vector<std::string>& gt_classes, double tolerance_m);

/// Reads a class list (one name per line, line index = label). Throws
/// InputError naming the file when it is missing or empty.
std::vector<std::string> ReadClassList(const std::string& path);

}  // namespace semap
