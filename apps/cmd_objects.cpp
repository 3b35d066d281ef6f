// semap objects: the objects step of `semap map` run again on a finished
// result, with other settings (--refine, --expect, --object-merge, ...),
// without mapping the sequence again. Reads MAP_DIR (never writes there) and
// writes a new result to --out: the objects (objects.json, objects.csv,
// objects/), the labels they came from (labels/, map.pcd, map.ply,
// classes.txt), topdown.png, and cloud.pcd, poses.txt, posts.csv and
// beam_ends.csv, so that the result is itself a map that semap objects,
// query, render and grid read.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "semap/base/error.hpp"
#include "semap/base/settings.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/mapping/map_output.hpp"
#include "semap/mapping/map_plots.hpp"
#include "semap/mapping/mapping_settings.hpp"
#include "semap/mapping/posts_method.hpp"
#include "semap/mapping/saved_map.hpp"
#include "semap/objects/objects_file.hpp"
#include "semap/objects/objects_settings.hpp"
#include "semap/objects/objects_step.hpp"

namespace semap::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kExamples =
    "  semap objects out/seq --out out/seq-objects --expect chair=4,desk=3\n"
    "  semap objects out/none --out out/segments          # a --refine none map, refined afterwards\n"
    "  semap objects out/seq --out out/merge5 --object-merge 0.5 --min-object-points 2000\n";

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

nlohmann::json SummaryOf(const SavedMap& saved, const ObjectsStepResult& r, const SettingTable& settings,
                         const nlohmann::json& labels, size_t merged_points) {
  nlohmann::json objects = ObjectsSummary(r, saved.label_names);
  objects["refined"] = r.refined || saved.labels_refined;
  objects["input_labels_refined"] = saved.labels_refined;
  nlohmann::json summary;
  summary["semap_version"] = SEMAP_VERSION;
  summary["command"] = "objects";
  summary["input"] = saved.dir;
  summary["method"] = saved.method;
  summary["labels"] = labels;
  summary["map"] = {{"voxels", saved.map.size()}, {"voxel_m", saved.map.voxel_m()}, {"merged_points", merged_points}};
  summary["camera"] = CameraJson(saved.intrinsics, saved.dir + "/summary.json");
  // The step's timings join the others in time_ms ("objects_planes", ...), as in semap map.
  for (const auto& [stage, ms] : objects["time_ms"].items()) summary["time_ms"]["objects_" + stage] = ms;
  objects.erase("time_ms");
  summary["objects"] = objects;
  summary["config"] = SettingsJson(settings);
  // Where the poses came from, as semap render's --up auto reads it.
  summary["config"]["poses"] = saved.poses_source;
  summary["config"]["initial-pose"] = saved.initial_pose;
  return summary;
}

}  // namespace

int RunObjects(int argc, char** argv) {
  const Command command{"objects", "semap objects MAP_DIR --out DIR [options]", kExamples};
  std::string map_dir, out_dir;
  bool no_plots = false;
  ObjectsStepConfig config;
  SettingTable settings = Settings(config);
  settings.erase(std::remove_if(settings.begin(), settings.end(), [](const Setting& s) { return s.flag == "no-objects"; }),
                 settings.end());
  po::options_description options("semap objects options");
  options.add_options()
      ("map", po::value(&map_dir)->required()->value_name("DIR"), "output directory of semap map (read only)")
      ("out,o", po::value(&out_dir)->required()->value_name("DIR"), "output directory (created or replaced)")
      ("no-plots", po::bool_switch(&no_plots), "do not draw topdown.png");
  po::options_description objects_options("Objects (planes, label refinement, instances)");
  AddSettings(objects_options, settings);
  options.add(objects_options);
  po::positional_options_description positional;
  positional.add("map", 1);
  po::variables_map vm;
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;
  Validate(config);
  const bool quiet = vm["quiet"].as<bool>();

  const auto start = std::chrono::steady_clock::now();
  const SavedMap saved = ReadSavedMap(map_dir);
  const double read_ms = MsSince(start);
  // A map in its first camera's frame, or in a ground truth's whose +y is
  // down, has no floor at the lowest z and no walls along z.
  config.planes.z_up = MapZIsUp(saved.poses_source, saved.initial_pose, saved.poses);
  OutputRules rules{"objects", "--out", {map_dir}, {}};
  if (vm.count("config")) rules.read.push_back(vm["config"].as<std::string>());
  OutputDir out(out_dir, rules);
  if (!quiet && saved.labels_refined && config.refine.mode == RefineMode::kSegments) {
    PrintNote("the labels of " + map_dir + " were refined by its run already; they are refined again");
  }

  if (saved.has_sample_counts) {
    config.objects.centroid_min_samples = MinVoxelSamples(saved.min_voxel_samples, saved.intrinsics);
  } else if (!quiet) {
    PrintNote(map_dir + "/cloud.pcd has no depth samples per voxel (a result of an older semap): object centroids "
              "take every voxel");
  }
  if (!quiet && !saved.support.empty() && !saved.footprints) {
    PrintNote(map_dir + " has no beam_ends.csv (a result of an older semap): its pieces are joined by their posts only");
  }

  std::vector<Eigen::Isometry3d> poses_T_W_C;
  for (const StampedPose& p : saved.poses) poses_T_W_C.push_back(p.T_W_C);
  const ObjectsStepResult r = RunObjectsStep(saved.map, saved.label_names, saved.clouds, saved.support, poses_T_W_C,
                                             saved.intrinsics, config, saved.footprints ? &*saved.footprints : nullptr);
  const LabelClouds& labels = r.refined_clouds ? *r.refined_clouds : saved.clouds;

  const auto write_start = std::chrono::steady_clock::now();
  size_t merged_points = 0;
  const nlohmann::json labels_json = WriteLabelFiles(out, saved.map, saved.label_names, labels, &merged_points);
  WriteObjectFiles(out, saved.map, r.objects, saved.label_names);
  WriteMapCloud(out, saved.map);
  WriteTumTrajectory(out.Path("poses.txt"), saved.poses);
  for (const char* name : {"posts.csv", "beam_ends.csv"}) {
    const fs::path from = fs::path(map_dir) / name;
    if (fs::exists(from)) WriteViaTempFile(out.Path(name), [&](const std::string& tmp) { fs::copy_file(from, tmp); });
  }
  if (!no_plots) {
    std::vector<ObjectBox2D> boxes;
    for (const MapObject& o : r.objects) boxes.push_back({o.id, o.label, o.aabb_min_W, o.aabb_max_W});
    SaveTopdownPng(out.Path("topdown.png"),
                   TopdownOf(saved.map, saved.label_names, labels, saved.poses,
                             WorldUpOfRun(saved.poses_source, saved.initial_pose, saved.poses), boxes));
  }
  nlohmann::json summary = SummaryOf(saved, r, settings, labels_json, merged_points);
  summary["time_ms"]["read"] = read_ms;
  summary["time_ms"]["write_outputs"] = MsSince(write_start);
  const std::string config_text = ConfigText(vm, settings);
  summary["config"]["config_ini"] = config_text;
  WriteTextAtomic(out.Path("summary.json"), summary.dump(2) + "\n");
  WriteTextAtomic(out.Path("config.ini"), config_text);
  ThrowIfInterrupted();
  out.Commit();

  if (!quiet) {
    std::printf("objects: %s, from %zu voxels of %s; %.0f ms\n", DescribeObjects(r, saved.label_names).c_str(),
                saved.map.size(), map_dir.c_str(), MsSince(start));
    std::printf("outputs in %s/ (objects.json, objects.csv, objects/, labels/, map.pcd, summary.json)\n",
                out.final_dir().c_str());
  }
  return kOk;
}

}  // namespace semap::cli
