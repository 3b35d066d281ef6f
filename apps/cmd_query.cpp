// semap query: the searchable object database of a map. Reads OUT_DIR's
// objects.json only (no re-clustering) and prints the objects that match:
// by label, near a point, by size; as a table, JSON (objects.json's own
// records) or CSV (objects.csv's columns).
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli.hpp"
#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/io/object_records.hpp"
#include "semap/objects/object_query.hpp"
#include "semap/objects/objects_file.hpp"

namespace semap::cli {

namespace {

namespace fs = std::filesystem;

Eigen::Vector3d ParsePoint(const std::string& text) {
  std::stringstream in(text);
  Eigen::Vector3d p;
  std::string item;
  for (int i = 0; i < 3; ++i) {
    size_t used = 0;
    if (!std::getline(in, item, ',')) throw UsageError("--near", "must be x,y,z in metres, not '" + Excerpt(text) + "'");
    try {
      p[i] = std::stod(Trim(item), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != Trim(item).size() || !std::isfinite(p[i])) {
      throw UsageError("--near", "must be x,y,z in metres, not '" + Excerpt(text) + "'");
    }
  }
  if (std::getline(in, item, ',')) throw UsageError("--near", "must be x,y,z in metres, not '" + Excerpt(text) + "'");
  return p;
}

void PrintTable(const std::vector<ObjectRecord>& records, const std::vector<size_t>& hits, const ObjectQuery& q) {
  std::printf("%5s  %-16s %26s %9s", "id", "label", "centroid [m]", "points");
  if (q.near_W) std::printf(" %10s", "distance");
  std::printf("\n");
  for (size_t i : hits) {
    const ObjectRecord& r = records[i];
    std::printf("%5d  %-16s %8.3f %8.3f %8.3f %9zu", r.id, Excerpt(r.label, 16).c_str(), r.centroid_W.x(),
                r.centroid_W.y(), r.centroid_W.z(), r.points);
    if (q.near_W) std::printf(" %9.3fm", DistanceToBox(r, *q.near_W));
    std::printf("\n");
  }
  std::printf("%zu of %zu objects\n", hits.size(), records.size());
}

}  // namespace

int RunQuery(int argc, char** argv) {
  const Command command{
      "query", "semap query OUT_DIR [--label L] [--near x,y,z] [--radius R] [--min-points N] [--format F]",
      "  semap query out/seq --label chair                      # where are the chairs\n"
      "  semap query out/seq --near 1.2,0.4,0.8 --radius 1      # what is within 1 m of this point\n"
      "  semap query out/seq --label monitor --format json | jq '.objects | length'   # how many monitors\n"};
  std::string dir, label, near, format = "table";
  ObjectQuery query;
  int min_points = 0;
  po::options_description options("Object queries (objects.json of a semap map or semap objects output)");
  options.add_options()
      ("dir", po::value(&dir)->required()->value_name("OUT_DIR"), "a semap map output directory")
      ("label", po::value(&label)->value_name("L"), "only objects of this label")
      ("near", po::value(&near)->value_name("X,Y,Z"), "only objects within --radius of this point [m], nearest first")
      ("radius", po::value(&query.radius_m)->value_name("R"), "with --near: distance to the object's box [m] (default 1)")
      ("min-points", po::value(&min_points)->value_name("N"), "only objects with at least N points")
      ("format", po::value(&format)->value_name("F"), "table (default), json ({\"objects\": [...]}) or csv");
  po::positional_options_description positional;
  positional.add("dir", 1);
  po::variables_map vm;
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;
  if (format != "table" && format != "json" && format != "csv") {
    throw UsageError("--format", "must be table, json or csv, not '" + Excerpt(format) + "'");
  }
  if (min_points < 0) throw UsageError("--min-points", "must be >= 0");
  if (vm.count("radius") && !vm.count("near")) throw UsageError("--radius", "needs --near");
  if (vm.count("label")) query.label = label;
  if (vm.count("near")) query.near_W = ParsePoint(near);
  query.min_points = static_cast<size_t>(min_points);
  Validate(query);

  const std::string path = (fs::path(dir) / "objects.json").string();
  if (!fs::exists(path)) {
    throw InputError(path, "no such file (semap map writes it unless --no-objects)");
  }
  const std::vector<ObjectRecord> records = ReadObjectsJson(path);
  const std::vector<size_t> hits = FindObjects(records, query);
  if (format == "table") {
    PrintTable(records, hits, query);
  } else if (format == "csv") {
    std::vector<ObjectRecord> chosen;
    for (size_t i : hits) chosen.push_back(records[i]);
    WriteObjectsCsv(std::cout, chosen);
  } else {
    // The file's own records, so the fields are exactly objects.json's.
    std::ifstream in = OpenText(path, "objects file");
    const nlohmann::json file = nlohmann::json::parse(in);
    nlohmann::json objects = nlohmann::json::array();
    for (size_t i : hits) objects.push_back(file.at("objects").at(i));
    std::cout << nlohmann::json{{"objects", objects}}.dump(2) << "\n";
  }
  return kOk;
}

}  // namespace semap::cli
