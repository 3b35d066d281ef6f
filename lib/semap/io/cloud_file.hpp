// Point-cloud files for viewers (CloudCompare, MeshLab, PCL, Open3D): binary
// PCD and binary little-endian PLY, written atomically. Loading is provided
// for evaluation and tests.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <functional>
#include <string>

namespace semap {

/// The formats in which semap writes its label clouds and merged map
/// (--formats): PCD, PLY or both.
struct CloudFormats {
  bool pcd = true;
  bool ply = true;
};

/// "pcd", "ply" or both comma-separated, in any order; throws
/// UsageError("--formats") otherwise.
CloudFormats ParseCloudFormats(const std::string& text);
/// "pcd,ply", "pcd" or "ply".
std::string ToString(const CloudFormats& formats);

/// Writes binary PCD. Instantiated for PointXYZ, PointXYZRGB, PointXYZL,
/// PointXYZRGBL. Throws Error with the path on failure.
template <typename PointT>
void SavePcd(const std::string& path, const pcl::PointCloud<PointT>& cloud);

/// Writes binary PLY (vertices only; "label" as a uint property where the
/// point type has one). Same instantiations. Empty clouds give a valid file.
template <typename PointT>
void SavePly(const std::string& path, const pcl::PointCloud<PointT>& cloud);

/// Fills points [first, first + count) of a cloud that is never held
/// whole (a map's voxels written straight to a file): called with
/// consecutive ranges from the first point on, `count` at most 32768.
template <typename PointT>
using PointBlockFill = std::function<void(size_t first, size_t count, PointT* points)>;

/// SavePcd and SavePly of a cloud of `points` points given block by block.
template <typename PointT>
void SavePcd(const std::string& path, size_t points, const PointBlockFill<PointT>& fill);
template <typename PointT>
void SavePly(const std::string& path, size_t points, const PointBlockFill<PointT>& fill);
/// Both at once, each block filled once (the fill's work is not doubled); an
/// empty path leaves that format out. Each file is replaced atomically.
template <typename PointT>
void SaveClouds(const std::string& pcd_path, const std::string& ply_path, size_t points,
                const PointBlockFill<PointT>& fill);

/// What a load does with a point whose x, y or z is not a finite number:
/// an InputError naming the point (semap's own files never hold one), or
/// the point left out (clouds of other tools, which mark invalid pixels so).
enum class NonFinitePoints { kReject, kSkip };

/// Reads a PCD or PLY file (by extension) into `cloud`; fields missing in the
/// file are zero. Throws InputError naming the file when it cannot be parsed.
template <typename PointT>
void LoadCloud(const std::string& path, pcl::PointCloud<PointT>& cloud,
               NonFinitePoints non_finite = NonFinitePoints::kReject);

/// A map's voxels as binary PCD with a count per point (x y z rgb count:
/// PointXYZRGBL with `label` written as the uint field "count"), and read
/// back the same way; LoadCountedCloud returns false when the file has no
/// "count" field (the counts are then 0). A non-finite point is an InputError.
void SaveCountedPcd(const std::string& path, size_t points, const PointBlockFill<pcl::PointXYZRGBL>& fill);
bool LoadCountedCloud(const std::string& path, pcl::PointCloud<pcl::PointXYZRGBL>& cloud);

}  // namespace semap
