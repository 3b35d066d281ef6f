// The files of the objects step: objects.json (io/object_records.hpp's
// format), objects.csv (one row per object: id, label, centroid, boxes,
// points, frames seen, score, posts) and objects/<label>_<id>.pcd (each
// instance's voxels: mean position and colour). Written atomically.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "semap/io/atomic_file.hpp"
#include "semap/io/object_records.hpp"
#include "semap/mapping/voxel_map.hpp"
#include "semap/objects/map_objects.hpp"

namespace semap {

/// The records of `objects` as objects.json holds them.
std::vector<ObjectRecord> ToRecords(const std::vector<MapObject>& objects, const std::vector<std::string>& label_names);

/// objects.csv of `records`: to a stream, or atomically to a file.
void WriteObjectsCsv(std::ostream& os, const std::vector<ObjectRecord>& records);
void WriteObjectsCsv(const std::string& path, const std::vector<ObjectRecord>& records);

/// Writes objects.json, objects.csv and objects/<label>_<id>.pcd into `out`.
void WriteObjectFiles(const OutputDir& out, const VoxelMap& map, const std::vector<MapObject>& objects,
                      const std::vector<std::string>& label_names);

}  // namespace semap
