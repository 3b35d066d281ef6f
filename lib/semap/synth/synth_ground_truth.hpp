// Ground truth of a synthetic sequence: the noise-free labeled surface seen
// in its frames, one point per voxel (gt_labels.pcd).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <vector>

#include "semap/io/camera.hpp"
#include "semap/synth/synth_render.hpp"

namespace semap {

/// Accumulates the noise-free surface points seen in the frames, one point
/// and label per voxel (the first one observed).
class GroundTruthSurface {
 public:
  explicit GroundTruthSurface(double voxel_m);
  /// Adds pixels where `sensor_depth` (CV_16UC1) has a reading, at their
  /// true depth, labels from `labels` (CV_32SC1).
  void Add(const RenderedView& view, const cv::Mat& labels, const cv::Mat& sensor_depth,
           const Intrinsics& intrinsics, const Eigen::Isometry3d& T_W_C);
  const pcl::PointCloud<pcl::PointXYZL>& cloud() const { return cloud_; }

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
};

}  // namespace semap
