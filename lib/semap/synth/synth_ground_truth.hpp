// Ground truth of a synthetic sequence: the noise-free labeled surface seen
// in its frames, one point per voxel (gt_labels.pcd), and the object
// instances that surface shows (gt_objects.json).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <vector>

#include "semap/io/camera.hpp"
#include "semap/io/object_records.hpp"
#include "semap/synth/synth_render.hpp"
#include "semap/synth/synth_scene.hpp"

namespace semap {

/// Accumulates the noise-free surface points seen in the frames, one point,
/// label and object instance per voxel (the first one observed).
class GroundTruthSurface {
 public:
  explicit GroundTruthSurface(double voxel_m);
  /// Adds pixels where `sensor_depth` (CV_16UC1) has a reading, at their
  /// true depth, labels from `labels` and instances from `objects` (both
  /// CV_32SC1: LabelImage and ObjectImage).
  void Add(const RenderedView& view, const cv::Mat& labels, const cv::Mat& objects, const cv::Mat& sensor_depth,
           const Intrinsics& intrinsics, const Eigen::Isometry3d& T_W_C);
  const pcl::PointCloud<pcl::PointXYZL>& cloud() const { return cloud_; }
  /// Object index (into SynthScene::objects, -1 = background) of each cloud point.
  const std::vector<int>& objects() const { return objects_; }
  double voxel_m() const { return voxel_m_; }

 private:
  struct Block {
    uint64_t key = 0;   ///< packed 4x4x4 block coordinates; 0 = empty slot
    uint64_t mask = 0;  ///< occupied voxels of the block
  };
  /// Marks the voxel (21-bit packed cell key); false if it was occupied.
  bool Insert(uint64_t key);
  Block* FindOrAddBlock(uint64_t block_key);

  double voxel_m_;
  std::vector<Block> blocks_;  ///< open addressing hash table
  size_t used_ = 0;
  std::vector<uint64_t> row_keys_;  ///< voxel of each pixel of the previous row (skips repeats)
  pcl::PointCloud<pcl::PointXYZL> cloud_;
  std::vector<int> objects_;
};

/// The instances of `scene` that `surface` holds a voxel of, by id: id =
/// object index + 1, label = its class name, name = SynthObject::name;
/// centroid and AABB of its surface points (one per voxel), voxel count.
GroundTruthObjects ObservedObjects(const SynthScene& scene, const GroundTruthSurface& surface);

}  // namespace semap
