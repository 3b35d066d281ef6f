#include "semap/export.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cstring>
#include <fstream>
#include <ostream>
#include <sstream>
#include <type_traits>

#include "semap/atomic_file.hpp"
#include "semap/error.hpp"

namespace semap {

// PCL's writers refuse empty clouds, and semap writes empty label clouds on
// purpose, so the (simple) binary writers are our own; reading uses PCL.
namespace {

template <typename PointT>
constexpr bool kHasRgb = std::is_same_v<PointT, pcl::PointXYZRGB> ||
                         std::is_same_v<PointT, pcl::PointXYZRGBL>;
template <typename PointT>
constexpr bool kHasLabel = std::is_same_v<PointT, pcl::PointXYZL> ||
                           std::is_same_v<PointT, pcl::PointXYZRGBL>;

template <typename T>
void Put(std::string& buf, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  buf.append(bytes, sizeof(T));
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// Number of points declared by a PCD or PLY header, or -1 if unknown.
long DeclaredPoints(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (int i = 0; i < 40 && std::getline(in, line); ++i) {
    std::istringstream words(line);
    std::string a, b;
    long n = -1;
    words >> a;
    if (a == "POINTS" && (words >> n)) return n;
    if (a == "element" && (words >> b >> n) && b == "vertex") return n;
    if (a == "DATA" || a == "end_header") break;
  }
  return -1;
}

}  // namespace

template <typename PointT>
void SavePcd(const std::string& path, const pcl::PointCloud<PointT>& cloud) {
  std::string fields = "x y z", sizes = "4 4 4", types = "F F F", counts = "1 1 1";
  if constexpr (kHasRgb<PointT>) fields += " rgb", sizes += " 4", types += " F", counts += " 1";
  if constexpr (kHasLabel<PointT>) fields += " label", sizes += " 4", types += " U", counts += " 1";
  const size_t n = cloud.size();
  std::ostringstream header;
  header << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " << fields
         << "\nSIZE " << sizes << "\nTYPE " << types << "\nCOUNT " << counts << "\nWIDTH " << n
         << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA binary\n";
  std::string body;
  body.reserve(n * 20);
  for (const auto& p : cloud.points) {
    Put(body, p.x), Put(body, p.y), Put(body, p.z);
    if constexpr (kHasRgb<PointT>) Put(body, p.rgba);
    if constexpr (kHasLabel<PointT>) Put(body, p.label);
  }
  WriteFileAtomic(path, [&](std::ostream& out) {
    out << header.str();
    out.write(body.data(), static_cast<std::streamsize>(body.size()));
  });
}

template <typename PointT>
void SavePly(const std::string& path, const pcl::PointCloud<PointT>& cloud) {
  const size_t n = cloud.size();
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\ncomment written by semap\nelement vertex " << n
         << "\nproperty float x\nproperty float y\nproperty float z\n";
  if constexpr (kHasRgb<PointT>) {
    header << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  }
  if constexpr (kHasLabel<PointT>) header << "property uint label\n";
  header << "end_header\n";
  std::string body;
  body.reserve(n * 19);
  for (const auto& p : cloud.points) {
    Put(body, p.x), Put(body, p.y), Put(body, p.z);
    if constexpr (kHasRgb<PointT>) Put(body, p.r), Put(body, p.g), Put(body, p.b);
    if constexpr (kHasLabel<PointT>) Put(body, static_cast<uint32_t>(p.label));
  }
  WriteFileAtomic(path, [&](std::ostream& out) {
    out << header.str();
    out.write(body.data(), static_cast<std::streamsize>(body.size()));
  });
}

template <typename PointT>
void LoadCloud(const std::string& path, pcl::PointCloud<PointT>& cloud) {
  cloud.clear();
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw InputError(path, "cannot open point cloud");
  probe.close();
  const long declared = DeclaredPoints(path);
  if (declared == 0) return;  // PCL's readers reject valid empty files
  // PCL 1.13's PCDReader dereferences garbage (segfault) when the header
  // has no point count, so such files are rejected before PCL sees them.
  if (declared < 0) throw InputError(path, "not a point cloud file (no point count in the header)");
  int rc = -1;
  if (EndsWith(path, ".pcd")) {
    pcl::PCDReader reader;
    rc = reader.read(path, cloud);
  } else if (EndsWith(path, ".ply")) {
    pcl::PLYReader reader;
    rc = reader.read(path, cloud);
  } else {
    throw InputError(path, "unknown point cloud format (expected .pcd or .ply)");
  }
  if (rc < 0) throw InputError(path, "cannot parse point cloud (PCL error " + std::to_string(rc) + ")");
}

#define SEMAP_INSTANTIATE(T)                                                 \
  template void SavePcd<T>(const std::string&, const pcl::PointCloud<T>&); \
  template void SavePly<T>(const std::string&, const pcl::PointCloud<T>&); \
  template void LoadCloud<T>(const std::string&, pcl::PointCloud<T>&);
SEMAP_INSTANTIATE(pcl::PointXYZ)
SEMAP_INSTANTIATE(pcl::PointXYZRGB)
SEMAP_INSTANTIATE(pcl::PointXYZL)
SEMAP_INSTANTIATE(pcl::PointXYZRGBL)
#undef SEMAP_INSTANTIATE

}  // namespace semap
