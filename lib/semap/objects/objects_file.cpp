#include "semap/objects/objects_file.hpp"

#include <iomanip>
#include <ostream>

#include "semap/io/cloud_file.hpp"
#include "semap/io/csv.hpp"
#include "semap/io/labels.hpp"

namespace semap {

std::vector<ObjectRecord> ToRecords(const std::vector<MapObject>& objects, const std::vector<std::string>& names) {
  std::vector<ObjectRecord> records;
  records.reserve(objects.size());
  for (const MapObject& o : objects) {
    ObjectRecord r;
    r.id = o.id;
    r.label = names.at(o.label);
    r.centroid_W = o.centroid_W.cast<double>();
    r.aabb_min_W = o.aabb_min_W.cast<double>();
    r.aabb_max_W = o.aabb_max_W.cast<double>();
    r.obb = o.obb;
    r.points = o.voxels.size();
    r.frames = o.frames;
    if (o.score >= 0) r.score = o.score;
    r.posts.assign(o.support.begin(), o.support.end());
    records.push_back(std::move(r));
  }
  return records;
}

void WriteObjectsCsv(std::ostream& os, const std::vector<ObjectRecord>& records) {
  os << "id,label,centroid_x,centroid_y,centroid_z,aabb_min_x,aabb_min_y,aabb_min_z,aabb_max_x,aabb_max_y,"
        "aabb_max_z,obb_extent_x,obb_extent_y,obb_extent_z,points,frames_seen,score,posts\n"
     << std::setprecision(7);
  for (const ObjectRecord& r : records) {
    const Eigen::Vector3d e = r.obb ? r.obb->extents_m : Eigen::Vector3d::Zero();
    os << r.id << "," << CsvField(r.label) << "," << r.centroid_W.x() << "," << r.centroid_W.y() << ","
       << r.centroid_W.z() << "," << r.aabb_min_W.x() << "," << r.aabb_min_W.y() << "," << r.aabb_min_W.z() << ","
       << r.aabb_max_W.x() << "," << r.aabb_max_W.y() << "," << r.aabb_max_W.z() << "," << e.x() << "," << e.y()
       << "," << e.z() << "," << r.points << "," << r.frames.size() << ",";
    if (r.score) os << *r.score;
    os << "," << r.posts.size() << "\n";
  }
}

void WriteObjectsCsv(const std::string& path, const std::vector<ObjectRecord>& records) {
  WriteFileAtomic(path, [&](std::ostream& os) { WriteObjectsCsv(os, records); });
}

void WriteObjectFiles(const OutputDir& out, const VoxelMap& map, const std::vector<MapObject>& objects,
                      const std::vector<std::string>& names) {
  const std::vector<ObjectRecord> records = ToRecords(objects, names);
  WriteObjectsJson(out.Path("objects.json"), records);
  WriteObjectsCsv(out.Path("objects.csv"), records);
  const std::vector<std::string> files = LabelFileNames(names);
  for (const MapObject& o : objects) {
    ColorCloud cloud;
    cloud.reserve(o.voxels.size());
    for (uint32_t v : o.voxels) cloud.push_back(map.Point(v));
    SavePcd(out.Path("objects/" + files[o.label] + "_" + std::to_string(o.id) + ".pcd"), cloud);
  }
}

}  // namespace semap
