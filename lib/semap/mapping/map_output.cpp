#include "semap/mapping/map_output.hpp"

#include <cstdio>
#include <future>
#include <nlohmann/json.hpp>
#include <ostream>

#include "semap/base/stopwatch.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/io/csv.hpp"
#include "semap/io/palette.hpp"
#include "semap/mapping/map_plots.hpp"
#include "semap/mapping/mapping_settings.hpp"

namespace semap {

namespace {

nlohmann::json Vec(const Eigen::Vector3f& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

nlohmann::json CameraJson(const Intrinsics& k, const std::string& source) {
  return {{"fx", k.fx},       {"fy", k.fy},         {"cx", k.cx},
          {"cy", k.cy},       {"width", k.width},   {"height", k.height},
          {"depth_scale", k.depth_scale},           {"source", source}};
}

nlohmann::json WriteLabelFiles(const OutputDir& out, const VoxelMap& map, const std::vector<std::string>& names,
                               const LabelClouds& clouds, size_t* merged_points, const CloudFormats& formats) {
  // Written straight from the map's voxels: no label cloud is built.
  const std::vector<std::vector<uint32_t>> members = clouds.Members();
  nlohmann::json labels_json = nlohmann::json::array();
  std::string classes;
  const std::vector<std::string> files = LabelFileNames(names);
  std::string index = "index,label,file,points\n";
  size_t merged = 0;
  for (int l = 0; l < static_cast<int>(names.size()); ++l) {
    const std::string& name = names[l];
    const std::string file = "labels/" + files[l] + (formats.pcd ? ".pcd" : ".ply");
    const std::vector<uint32_t>& voxels = members[l];
    // One pass over the label's voxels gives both files and the box.
    Eigen::Vector3f lo = Eigen::Vector3f::Zero(), hi = Eigen::Vector3f::Zero();
    const PointBlockFill<pcl::PointXYZRGB> fill = [&](size_t first, size_t count, pcl::PointXYZRGB* points) {
      for (size_t i = 0; i < count; ++i) {
        points[i] = map.Point(voxels[first + i]);
        const Eigen::Vector3f p = points[i].getVector3fMap();
        lo = first + i ? lo.cwiseMin(p) : p;
        hi = first + i ? hi.cwiseMax(p) : p;
      }
    };
    const std::string stem = out.Path("labels/" + files[l]);
    SaveClouds(formats.pcd ? stem + ".pcd" : "", formats.ply ? stem + ".ply" : "", voxels.size(), fill);
    classes += name + "\n";
    index += std::to_string(l) + "," + CsvField(name) + "," + CsvField(file) + "," + std::to_string(voxels.size()) +
             "\n";
    merged += voxels.size();
    nlohmann::json entry = {{"label", name}, {"file", file}, {"points", voxels.size()}};
    entry["bbox_min_m"] = voxels.empty() ? nlohmann::json(nullptr) : Vec(lo);
    entry["bbox_max_m"] = voxels.empty() ? nlohmann::json(nullptr) : Vec(hi);
    labels_json.push_back(entry);
  }
  // The merged map: every label's points in turn, in its palette colour.
  // Blocks come in order, so a cursor (label, point) follows them.
  size_t label = 0, next = 0;
  const PointBlockFill<pcl::PointXYZRGBL> fill_merged = [&](size_t first, size_t count, pcl::PointXYZRGBL* points) {
    if (first == 0) label = 0, next = 0;
    for (size_t i = 0; i < count; ++i) {
      while (next == members[label].size()) ++label, next = 0;
      const auto color = PaletteColor(static_cast<int>(label));
      const Eigen::Vector3f p = map.Position(members[label][next++]);
      pcl::PointXYZRGBL& q = points[i];
      q.x = p.x(), q.y = p.y(), q.z = p.z();
      q.r = color[0], q.g = color[1], q.b = color[2], q.a = 255;
      q.label = static_cast<uint32_t>(label);
    }
  };
  SaveClouds(formats.pcd ? out.Path("map.pcd") : "", formats.ply ? out.Path("map.ply") : "", merged, fill_merged);
  WriteTextAtomic(out.Path("classes.txt"), classes);
  WriteTextAtomic(out.Path("labels/index.csv"), index);
  if (merged_points) *merged_points = merged;
  return labels_json;
}

void WriteMapCloud(const OutputDir& out, const VoxelMap& map) {
  SaveCountedPcd(out.Path("cloud.pcd"), map.size(), [&](size_t first, size_t count, pcl::PointXYZRGBL* p) {
    for (size_t i = 0; i < count; ++i) {
      const auto v = static_cast<uint32_t>(first + i);
      const pcl::PointXYZRGB q = map.Point(v);
      p[i].x = q.x, p[i].y = q.y, p[i].z = q.z, p[i].rgba = q.rgba;
      p[i].label = map.Count(v);
    }
  });
}

RunFileTimes WriteRunFiles(const OutputDir& out, const MapRun& run, const MapConfig& config) {
  Stopwatch lap;
  RunFileTimes t;
  const MapResult& result = run.result;
  WriteMapCloud(out, run.mapper.map());
  t.cloud_ms = lap.Lap();
  WriteTumTrajectory(out.Path("poses.txt"), result.poses);
  run.mapper.method().WriteFiles(out);
  if (!result.registration.empty()) WriteRegistrationCsv(out.Path("registration.csv"), result.registration);
  if (result.detected_inline) {
    WriteFileAtomic(out.Path("detections.csv"), [&](std::ostream& o) { WriteDetectionsCsv(o, result.detections); });
  }
  t.tables_ms = lap.Lap();
  if (!config.no_plots) WriteProfilePlot(out, run);
  t.profile_ms = lap.Lap();
  return t;
}

void WriteMapOutputs(const OutputDir& out, const MapRun& run, const MapConfig& config, const PoseConfig& poses,
                     const std::string& config_text, const nlohmann::json& network,
                     const nlohmann::json& objects, const std::vector<ObjectBox2D>& object_boxes,
                     const RunFileTimes* run_files) {
  Stopwatch total, lap;
  const MapResult& result = run.result;
  const VoxelMap& map = run.mapper.map();
  const LabelingMethod& method = run.mapper.method();
  // topdown.png is drawn on a second thread while the files are written (it
  // only reads the map and the labels); with --threads 1 after them.
  double plots_ms = 0.0;
  auto plots = [&] {
    Stopwatch watch;
    if (!config.no_plots) WriteTopdownPlot(out, run, poses, object_boxes, config.threads);
    plots_ms = watch.Lap();
  };
  std::future<void> plots_done;
  if (config.threads > 1) plots_done = std::async(std::launch::async, plots);
  size_t merged_points = 0;
  nlohmann::json labels_json =
      WriteLabelFiles(out, map, method.label_names(), method.label_clouds(), &merged_points, config.formats);
  const double labels_ms = lap.Lap();
  const RunFileTimes files = run_files ? *run_files : WriteRunFiles(out, run, config);
  if (plots_done.valid()) {
    plots_done.get();  // rethrows what the thread threw
  } else {
    plots();
  }
  plots_ms += files.profile_ms;
  const double cloud_ms = files.cloud_ms, tables_ms = files.tables_ms;

  const double write_ms = total.Lap();
  nlohmann::json summary;
  summary["semap_version"] = SEMAP_VERSION;
  summary["method"] = config.method;
  method.Summarize(summary, labels_json);
  summary["labels"] = labels_json;
  summary["map"] = {{"voxels", map.size()}, {"voxel_m", map.voxel_m()}, {"merged_points", merged_points}};
  summary["frames"] = {{"associated", result.frames_total},
                       {"integrated", result.frames_integrated},
                       {"skipped_without_pose", result.frames_without_pose},
                       {"failed_registration", result.frames_failed_registration},
                       {"skipped_failed_registration", result.frames_skipped_failed},
                       {"color_without_depth", result.unmatched_color}};
  summary["camera"] = CameraJson(result.intrinsics, result.intrinsics_source);
  summary["poses"] = {{"source", poses.source}, {"init_poses", poses.init_poses},
                      {"on_icp_failure", poses.integrate_failed ? "integrate" : "skip"}};
  if (poses.source == "icp") {
    summary["poses"]["icp"] = ToString(poses.registration.method);
    summary["poses"]["photometric"] = {{"mode", ToString(poses.registration.photometric)},
                                       {"used", result.photometric == "on"},
                                       {"check", result.photometric_reason}};
    const LoopClosureReport& l = result.loop_closure;
    summary["poses"]["loop_closure"] = {{"enabled", poses.registration.loop.enabled},
                                        {"loops", l.loops},
                                        {"optimized", l.optimized},
                                        {"converged", l.converged},
                                        {"iterations", l.iterations},
                                        {"max_correction_m", l.max_correction_m},
                                        {"map_rebuilt", result.reintegrated}};
  }
  const StageTimes& t = result.time;
  summary["time_ms"] = {{"wait_for_decode_and_registration", t.wait_ms}, {"register", t.register_ms},
                        {"cloud", t.cloud_ms},           {"integrate", t.integrate_ms},
                        {"labels", t.labels_ms},         {"finish", t.finish_ms},
                        {"network_inline", t.network_ms},
                        {"loop_closure", result.loop_closure.elapsed_ms}, {"rebuild_map", result.reintegrate_ms},
                        {"mapping_total", result.total_ms}, {"write_outputs", write_ms},
                        {"write_labels", labels_ms},     {"write_cloud", cloud_ms},
                        {"write_tables", tables_ms},     {"write_plots", plots_ms}};
  for (const auto& [stage, ms] : method.Timings()) summary["time_ms"][stage] = ms;
  summary["frames_per_s"] = result.total_ms > 0 ? 1000.0 * result.frames_integrated / result.total_ms : 0.0;
  if (!network.is_null()) summary["network"] = network;
  if (!objects.is_null()) {
    // Its timings join the others in time_ms ("objects_planes", ...).
    nlohmann::json block = objects;
    if (block.contains("time_ms")) {
      for (const auto& [stage, ms] : block["time_ms"].items()) summary["time_ms"]["objects_" + stage] = ms;
      block.erase("time_ms");
    }
    summary["objects"] = block;
  }
  summary["config"] = MapSettingsJson(config, poses);  // every setting, keyed by flag
  summary["config"]["config_ini"] = config_text;
  WriteTextAtomic(out.Path("summary.json"), summary.dump(2) + "\n");
}

}  // namespace semap
