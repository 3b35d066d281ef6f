// The files of a `semap map` result: per-label clouds, the merged labeled
// map, cloud.pcd (the whole registered map), classes.txt, poses.txt,
// summary.json, registration.csv (ICP) and the labeling method's own files
// (labels_selected.csv and profile.csv, posts.pcd and posts.csv), and unless
// --no-plots profile.png and topdown.png (map_plots.hpp). Every file is
// written atomically into an OutputDir.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "semap/io/atomic_file.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/mapping/pipeline.hpp"
#include "semap/plots/topdown_plot.hpp"

namespace semap {

/// summary.json's "camera" block: the intrinsics and where they came from
/// (ReadSavedMap reads it back).
nlohmann::json CameraJson(const Intrinsics& intrinsics, const std::string& source);

/// The label files of `clouds` over `map`: labels/<file>.pcd and .ply,
/// labels/index.csv, classes.txt and the merged map.pcd and map.ply (each
/// point in its label's palette colour, one point per membership), in the
/// `formats` asked for (index.csv names the PCD file when there is one).
/// Returns the entries of summary.json's "labels" array; `merged_points`
/// gets the merged map's size.
nlohmann::json WriteLabelFiles(const OutputDir& out, const VoxelMap& map, const std::vector<std::string>& names,
                               const LabelClouds& clouds, size_t* merged_points = nullptr,
                               const CloudFormats& formats = {});

/// cloud.pcd: the whole registered map (every voxel at its mean position
/// and colour, labeled or not, and as "count" the depth samples that fell
/// into it: map.Count), written straight from the voxels.
void WriteMapCloud(const OutputDir& out, const VoxelMap& map);

/// Times of the files WriteRunFiles wrote [ms].
struct RunFileTimes {
  double cloud_ms = 0, tables_ms = 0, profile_ms = 0;
};

/// The files the objects step does not change, so that they can be written
/// while it runs: cloud.pcd, poses.txt, the labeling method's own files,
/// registration.csv, an inline detector's detections.csv and (unless
/// --no-plots) profile.png.
RunFileTimes WriteRunFiles(const OutputDir& out, const MapRun& run, const MapConfig& config);

/// Writes everything but the configuration file (and but the files of
/// WriteRunFiles when `run_files`, their times, is given). `config_text` is the
/// configuration as written to config.ini, embedded in summary.json;
/// `network` (when not null) describes a network run inline and becomes
/// summary.json's "network" block; `objects` (when not null) its "objects"
/// block, and `object_boxes` are drawn in topdown.png. An inline detector's
/// boxes are written as detections.csv.
void WriteMapOutputs(const OutputDir& out, const MapRun& run, const MapConfig& config, const PoseConfig& poses,
                     const std::string& config_text, const nlohmann::json& network = nullptr,
                     const nlohmann::json& objects = nullptr, const std::vector<ObjectBox2D>& object_boxes = {},
                     const RunFileTimes* run_files = nullptr);

}  // namespace semap
