#include "semap/eval/map_scores.hpp"

#include <filesystem>
#include <tuple>

#include "semap/base/error.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/io/trajectory.hpp"

namespace semap {

namespace {

namespace fs = std::filesystem;

/// Throws InputError when a label of `cloud` has no line in `classes`.
void RequireClasses(const pcl::PointCloud<pcl::PointXYZL>& cloud, const std::vector<std::string>& classes,
                    const std::string& path) {
  for (const pcl::PointXYZL& p : cloud) {
    if (p.label >= classes.size()) {
      throw InputError(path, "label " + std::to_string(p.label) + " has no line in the class list (" +
                                 std::to_string(classes.size()) + " classes)");
    }
  }
}

}  // namespace

void Validate(const MapScoreConfig& config) {
  if (!(config.tolerance_m > 0.0)) throw UsageError("--tolerance", "must be positive");
  if (!(config.max_dt_s > 0.0)) throw UsageError("--max-dt", "must be positive");
}

bool HasSemanticGroundTruth(const std::string& sequence_dir) {
  std::error_code ec;
  return fs::is_regular_file(fs::path(sequence_dir) / "gt_labels.pcd", ec) &&
         fs::is_regular_file(fs::path(sequence_dir) / "gt_classes.txt", ec);
}

MapScores ScoreMapDirectory(const std::string& map_dir, const std::string& sequence_dir,
                            const MapScoreConfig& config) {
  Validate(config);
  // The merged map: map.pcd, or map.ply for a result written with --formats ply.
  const bool ply_only = !fs::exists(fs::path(map_dir) / "map.pcd") && fs::exists(fs::path(map_dir) / "map.ply");
  const std::string pred_cloud_path = (fs::path(map_dir) / (ply_only ? "map.ply" : "map.pcd")).string();
  const std::string gt_cloud_path = (fs::path(sequence_dir) / "gt_labels.pcd").string();
  const std::vector<std::string> pred_classes = ReadClassList((fs::path(map_dir) / "classes.txt").string());
  const std::vector<std::string> gt_classes = ReadClassList((fs::path(sequence_dir) / "gt_classes.txt").string());
  pcl::PointCloud<pcl::PointXYZL> pred, gt;
  // A ground truth from another tool may mark invalid points with NaN.
  LoadCloud(pred_cloud_path, pred);
  LoadCloud(gt_cloud_path, gt, NonFinitePoints::kSkip);
  RequireClasses(pred, pred_classes, pred_cloud_path);
  RequireClasses(gt, gt_classes, gt_cloud_path);

  // The map in the ground truth's frame (ICP maps start at the first camera).
  MapScores result;
  MapAlignment& alignment = result.alignment;
  const std::string poses_path = (fs::path(map_dir) / "poses.txt").string();
  const std::string gt_poses_path = (fs::path(sequence_dir) / "groundtruth.txt").string();
  if (config.align == AlignMode::kNone) {
    alignment.reason = "--align none";
  } else if (!fs::exists(poses_path) || !fs::exists(gt_poses_path)) {
    alignment.reason = "no " + (fs::exists(poses_path) ? gt_poses_path : poses_path) + " to align by";
  } else {
    alignment = AlignMapToGroundtruth(ReadTumTrajectory(poses_path), ReadTumTrajectory(gt_poses_path), config.align,
                                      config.tolerance_m, config.max_dt_s);
  }
  if (alignment.applied) {
    const Eigen::Isometry3f T = alignment.T_gt_map.cast<float>();
    for (pcl::PointXYZL& p : pred) p.getVector3fMap() = T * p.getVector3fMap();
  }
  result.scores = EvaluateSemantic(pred, pred_classes, gt, gt_classes, config.tolerance_m);
  return result;
}

}  // namespace semap
