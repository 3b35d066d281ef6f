// Object instances as JSON files, one definition of each format for their
// writers and readers: objects.json (the instances a map's objects step
// found: `semap map`/`semap objects`) and gt_objects.json (the instances a
// synthetic sequence observed: `semap synth`). World frame W of the run's
// poses (objects.json) or of groundtruth.txt (gt_objects.json), metres.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace semap {

/// An oriented box: centre, full edge lengths along its own axes and the
/// rotation whose columns are those axes in W.
struct OrientedBox {
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();   ///< [m]
  Eigen::Vector3d extents_m = Eigen::Vector3d::Zero();  ///< full edge lengths, >= 0 [m]
  Eigen::Matrix3d R_W_B = Eigen::Matrix3d::Identity();  ///< box axes in W; "rotation" row-major in JSON
};

/// One predicted instance of objects.json. id, label, centroid, AABB and
/// points are required in the file; the rest may be absent (then empty).
struct ObjectRecord {
  int id = 0;                                              ///< unique in the file
  std::string label;                                       ///< class name, non-empty
  Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();    ///< centroid of its surface (MapObject) [m]
  Eigen::Vector3d aabb_min_W = Eigen::Vector3d::Zero();    ///< [m]
  Eigen::Vector3d aabb_max_W = Eigen::Vector3d::Zero();    ///< >= aabb_min_W per axis [m]
  std::optional<OrientedBox> obb;
  size_t points = 0;         ///< map points of the instance
  std::vector<int> frames;   ///< frame indices that saw it
  std::optional<double> score;
  std::vector<int> posts;    ///< indices of posts.csv rows (posts method)
};

/// objects.json: {"objects": [{"id", "label", "centroid": [x,y,z], "aabb_min",
/// "aabb_max", "obb": {"center", "extents", "rotation": [r00 .. r22]},
/// "points", "frames", "score", "posts"}, ...]} (obb and score only when
/// set). Written atomically; throws Error naming the file and the object
/// index on a non-finite value or an empty label.
void WriteObjectsJson(const std::string& path, const std::vector<ObjectRecord>& objects);

/// Reads objects.json. Throws InputError naming the file and, for a bad
/// record, "object <index>" and the field: missing file, malformed JSON, a
/// missing or mistyped field, a non-finite number, aabb_min > aabb_max, a
/// repeated id. Fields it does not know are ignored.
std::vector<ObjectRecord> ReadObjectsJson(const std::string& path);

/// The record in another frame: p_B = T_B_A * p_A. The AABB becomes the
/// axis-aligned box around the eight moved corners (it grows under rotation).
ObjectRecord Transformed(const ObjectRecord& record_A, const Eigen::Isometry3d& T_B_A);

/// One observed ground-truth instance of gt_objects.json.
struct GroundTruthObject {
  int id = 0;            ///< instance id, unique in the file
  std::string label;     ///< class name
  std::string name;      ///< e.g. "chair 3" (may be empty)
  Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();  ///< mean of its observed surface points [m]
  Eigen::Vector3d aabb_min_W = Eigen::Vector3d::Zero();  ///< of its observed surface points [m]
  Eigen::Vector3d aabb_max_W = Eigen::Vector3d::Zero();  ///< [m]
  size_t voxels = 0;     ///< observed surface voxels of size voxel_m
};

struct GroundTruthObjects {
  double voxel_m = 0.01;  ///< voxel size the surface was sampled at [m]
  std::vector<GroundTruthObject> objects;
};

/// gt_objects.json: {"voxel_m": 0.01, "objects": [{"id", "label", "name",
/// "centroid", "aabb_min", "aabb_max", "voxels"}, ...]}. Written atomically.
void WriteGroundTruthObjectsJson(const std::string& path, const GroundTruthObjects& objects);

/// Reads gt_objects.json; errors as ReadObjectsJson ("name" is optional).
GroundTruthObjects ReadGroundTruthObjectsJson(const std::string& path);

}  // namespace semap
