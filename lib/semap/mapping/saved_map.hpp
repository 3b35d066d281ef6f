// A finished `semap map` result read back from its directory, for the steps
// that run again on it (`semap objects`): the voxel map from cloud.pcd (each
// voxel's mean position, colour and depth samples, in the map's order), the label clouds
// from labels/index.csv and labels/<file>.pcd, the posts from posts.csv
// and their boxes' beam ends from beam_ends.csv (posts method only; older
// results have no beam_ends.csv), the poses from poses.txt and the camera and voxel size
// from summary.json. Every voxel of a label file must be a voxel of cloud.pcd.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "semap/io/camera.hpp"
#include "semap/io/trajectory.hpp"
#include "semap/mapping/detection_footprints.hpp"
#include "semap/mapping/label_clouds.hpp"
#include "semap/mapping/labeling_method.hpp"
#include "semap/mapping/voxel_map.hpp"

namespace semap {

struct SavedMap {
  std::string dir;
  std::string method;                     ///< summary.json "method" (hysteresis, posts)
  bool labels_refined = false;            ///< the labels were refined by the run's objects step
  std::string poses_source, initial_pose;  ///< summary.json's config: where the poses came from
  Intrinsics intrinsics;
  VoxelMap map{0.01};
  /// cloud.pcd gave each voxel's depth samples ("count"; map.Count()); a
  /// cloud.pcd of an older semap has none, and every voxel's Count() is 0.
  bool has_sample_counts = false;
  /// summary.json's config "min-voxel-samples" (0 when absent) [samples at 640x480]
  double min_voxel_samples = 0;
  std::vector<std::string> label_names;   ///< labels/index.csv order (label l = index l)
  LabelClouds clouds{0};
  std::vector<SupportPoint> support;      ///< posts.csv rows (id = row, 0-based); none without the file
  std::optional<DetectionFootprints> footprints;  ///< beam_ends.csv; none without the file
  Trajectory poses;                       ///< poses.txt
};

/// Reads the result in `dir`. Throws InputError naming the file (and line,
/// for CSV and JSON fields) on a missing or malformed file, and on a label
/// voxel that cloud.pcd lacks.
SavedMap ReadSavedMap(const std::string& dir);

/// The files ReadSavedMap reads from `dir` (for the output rules of a command
/// that writes elsewhere).
std::vector<std::string> SavedMapFiles(const std::string& dir);

}  // namespace semap
