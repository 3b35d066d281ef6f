#include "semap/mapping/saved_map.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/io/csv.hpp"
#include "semap/mapping/posts_file.hpp"

namespace semap {

namespace {

namespace fs = std::filesystem;

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in = OpenText(path, "summary");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) throw InputError(path, "not a JSON object");
  return j;
}

/// summary.json's field `a.b` as a number; throws naming the field.
double Number(const std::string& path, const nlohmann::json& j, const char* block, const char* field) {
  const auto b = j.find(block);
  if (b == j.end() || !b->is_object() || !b->contains(field) || !(*b)[field].is_number()) {
    throw InputError(path, std::string("field ") + block + "." + field + " is missing or not a number");
  }
  return (*b)[field].get<double>();
}

std::string Text(const nlohmann::json& j, const char* block, const char* field) {
  const auto b = j.find(block);
  if (b == j.end() || !b->is_object()) return "";
  const auto f = b->find(field);
  return f != b->end() && f->is_string() ? f->get<std::string>() : "";
}

void ReadSummary(const std::string& path, SavedMap& m) {
  const nlohmann::json j = ReadJson(path);
  if (!j.contains("method") || !j["method"].is_string()) throw InputError(path, "field method is missing");
  m.method = j["method"].get<std::string>();
  const double voxel_m = Number(path, j, "map", "voxel_m");
  if (!(voxel_m > 0 && voxel_m <= 10)) throw InputError(path, "map.voxel_m must be in (0, 10]");
  m.map = VoxelMap(voxel_m);
  Intrinsics& k = m.intrinsics;
  k.fx = Number(path, j, "camera", "fx");
  k.fy = Number(path, j, "camera", "fy");
  k.cx = Number(path, j, "camera", "cx");
  k.cy = Number(path, j, "camera", "cy");
  k.width = static_cast<int>(std::clamp(Number(path, j, "camera", "width"), 0.0, 1e5));
  k.height = static_cast<int>(std::clamp(Number(path, j, "camera", "height"), 0.0, 1e5));
  k.depth_scale = Number(path, j, "camera", "depth_scale");
  m.poses_source = Text(j, "config", "poses");
  const auto config = j.find("config");
  if (config != j.end() && config->is_object() && config->contains("min-voxel-samples")) {
    m.min_voxel_samples = Number(path, j, "config", "min-voxel-samples");
  }
  m.initial_pose = Text(j, "config", "initial-pose");
  const auto objects = j.find("objects");
  m.labels_refined = objects != j.end() && objects->is_object() && objects->value("refined", false);
}

/// labels/index.csv: "index,label,file,points", indices 0, 1, ... in order.
void ReadLabels(const fs::path& dir, SavedMap& m) {
  const std::string path = (dir / "labels" / "index.csv").string();
  std::ifstream in = OpenText(path, "label index");
  CsvReader reader(in, path, CsvOptions{/*comments=*/false});
  CsvRecord record;
  std::vector<std::string> files;
  bool header = false;
  while (reader.Next(record)) {
    const std::vector<std::string>& f = record.fields;
    if (!header) {
      if (f.size() < 3 || f[0] != "index" || f[1] != "label" || f[2] != "file") {
        throw InputError(path, record.line, "expected header 'index,label,file,points'");
      }
      header = true;
      continue;
    }
    if (f.size() < 3) throw InputError(path, record.line, "expected 4 columns");
    if (CsvNumber(path, record, 0, "index") != static_cast<double>(files.size())) {
      throw InputError(path, record.line, "index must be " + std::to_string(files.size()) + " (rows in order)");
    }
    if (f[1].empty()) throw InputError(path, record.line, "label is empty");
    const fs::path file(f[2]);
    if (file.is_absolute() || file.lexically_normal().string().rfind("labels/", 0) != 0) {
      throw InputError(path, record.line, "file must lie in labels/, got '" + f[2] + "'");
    }
    m.label_names.push_back(f[1]);
    files.push_back(f[2]);
  }
  if (!header) throw InputError(path, "empty (expected header 'index,label,file,points')");
  m.clouds = LabelClouds(static_cast<int>(files.size()));
  for (size_t l = 0; l < files.size(); ++l) {
    const std::string file = (dir / files[l]).string();
    ColorCloud cloud;
    LoadCloud(file, cloud);
    std::vector<uint32_t> voxels;
    voxels.reserve(cloud.size());
    for (size_t i = 0; i < cloud.size(); ++i) {
      const int64_t v = m.map.Find(m.map.KeyOf(cloud.points[i].getVector3fMap()));
      if (v < 0) throw InputError(file, "point " + std::to_string(i) + " is no voxel of cloud.pcd");
      voxels.push_back(static_cast<uint32_t>(v));
    }
    m.clouds.Add(static_cast<int>(l), voxels, m.map);
  }
}

/// posts.csv rows as support points: labels by name, the frame by timestamp.
void ReadSupport(const std::string& path, SavedMap& m) {
  const std::vector<PostRecord> posts = ReadPostsCsv(path);
  m.support.reserve(posts.size());
  for (size_t i = 0; i < posts.size(); ++i) {
    const PostRecord& p = posts[i];
    const auto name = std::find(m.label_names.begin(), m.label_names.end(), p.label);
    if (name == m.label_names.end()) {
      throw InputError(path, static_cast<int>(i) + 2, "label '" + p.label + "' is not in labels/index.csv");
    }
    const auto pose = std::lower_bound(m.poses.begin(), m.poses.end(), p.timestamp,
                                       [](const StampedPose& s, double t) { return s.timestamp < t; });
    const uint32_t frame = pose != m.poses.end() ? static_cast<uint32_t>(pose - m.poses.begin()) : 0;
    m.support.push_back({p.position_W, static_cast<int>(name - m.label_names.begin()), p.score_mean,
                         static_cast<uint32_t>(i), frame});
  }
}

}  // namespace

std::vector<std::string> SavedMapFiles(const std::string& dir) {
  const fs::path d(dir);
  return {(d / "summary.json").string(), (d / "cloud.pcd").string(), (d / "labels").string(),
          (d / "posts.csv").string(), (d / "beam_ends.csv").string(), (d / "poses.txt").string()};
}

SavedMap ReadSavedMap(const std::string& dir) {
  const fs::path d(dir);
  if (!fs::is_directory(d)) throw InputError(dir, "not a directory (expected the output of semap map)");
  SavedMap m;
  m.dir = dir;
  ReadSummary((d / "summary.json").string(), m);
  pcl::PointCloud<pcl::PointXYZRGBL> counted;
  m.has_sample_counts = LoadCountedCloud((d / "cloud.pcd").string(), counted);
  ColorCloud means;
  means.reserve(counted.size());
  std::vector<uint32_t> samples;
  if (m.has_sample_counts) samples.reserve(counted.size());
  for (const auto& p : counted) {
    pcl::PointXYZRGB q;
    q.x = p.x, q.y = p.y, q.z = p.z, q.rgba = p.rgba;
    means.push_back(q);
    if (m.has_sample_counts) samples.push_back(p.label);
  }
  m.map = VoxelMap::FromVoxels(m.map.voxel_m(), means, std::move(samples));
  ReadLabels(d, m);
  m.poses = ReadTumTrajectory((d / "poses.txt").string());
  if (fs::exists(d / "posts.csv")) ReadSupport((d / "posts.csv").string(), m);
  if (fs::exists(d / "beam_ends.csv")) m.footprints = ReadBeamEndsCsv((d / "beam_ends.csv").string(), m.label_names);
  return m;
}

}  // namespace semap
