// Point-cloud files for viewers (CloudCompare, MeshLab, PCL, Open3D): binary
// PCD and binary little-endian PLY, written atomically. Loading is provided
// for evaluation and tests.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <string>

namespace semap {

/// Writes binary PCD. Instantiated for PointXYZ, PointXYZRGB, PointXYZL,
/// PointXYZRGBL. Throws Error with the path on failure.
template <typename PointT>
void SavePcd(const std::string& path, const pcl::PointCloud<PointT>& cloud);

/// Writes binary PLY (vertices only; "label" as a uint property where the
/// point type has one). Same instantiations. Empty clouds give a valid file.
template <typename PointT>
void SavePly(const std::string& path, const pcl::PointCloud<PointT>& cloud);

/// Reads a PCD or PLY file (by extension) into `cloud`; fields missing in the
/// file are zero. Throws InputError naming the file when it cannot be parsed.
template <typename PointT>
void LoadCloud(const std::string& path, pcl::PointCloud<PointT>& cloud);

}  // namespace semap
