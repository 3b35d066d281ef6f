#include "semap/objects/objects_step.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "semap/base/error.hpp"
#include "semap/base/stopwatch.hpp"
#include "semap/objects/voxel_components.hpp"

namespace semap {

namespace {

// `labels` with every object's voxels in its object's label (and in no
// other): the voxels a look-alike merge moved change label.
LabelClouds LabelsOfObjects(const VoxelMap& map, const LabelClouds& labels, const std::vector<MapObject>& objects) {
  std::unordered_map<uint32_t, int> moved;  // voxel -> its object's label
  for (const MapObject& o : objects) {
    for (uint32_t v : o.voxels) {
      if (!labels.Contains(v, o.label)) moved.emplace(v, o.label);
    }
  }
  std::vector<std::vector<uint32_t>> members = labels.Members();
  for (auto& m : members) {
    m.erase(std::remove_if(m.begin(), m.end(), [&](uint32_t v) { return moved.count(v) > 0; }), m.end());
  }
  for (const auto& [v, l] : moved) members[l].push_back(v);
  LabelClouds relabeled(labels.num_labels());
  for (int l = 0; l < labels.num_labels(); ++l) {
    std::sort(members[l].begin(), members[l].end());
    relabeled.Add(l, members[l], map);
  }
  return relabeled;
}

}  // namespace

void Validate(const ObjectsStepConfig& c) {
  Validate(c.planes);
  Validate(c.refine);
  Validate(c.objects);
  ParseExpect(c.expect);
  if (c.segment_cell_voxels < 1 || c.segment_cell_voxels > 100) {
    throw UsageError("segment cell voxels", "must be in [1, 100]");
  }
}

bool NeedsGeometry(const ObjectsStepConfig& config, const std::string& method_name) {
  return !config.skip && config.refine.mode != RefineMode::kNone && FindLabelingMethod(method_name).has_support;
}

MapGeometry FindMapGeometry(const VoxelMap& map, const ObjectsStepConfig& config) {
  Validate(config);
  Stopwatch laps;
  MapGeometry g;
  // The planes' pieces and the segments take the same cells (by default).
  const VoxelCells cells = FindVoxelCells(map, config.planes.cell_voxels);
  g.planes = FindDominantPlanes(map, cells, config.planes);
  g.planes_ms = laps.Lap();
  std::vector<uint8_t> off_planes(map.size());
  for (uint32_t i = 0; i < map.size(); ++i) off_planes[i] = g.planes.plane_of[i] < 0;
  g.segments = config.segment_cell_voxels == cells.cell_voxels
                   ? ConnectedComponents(cells, off_planes)
                   : ConnectedComponents(map, off_planes, config.segment_cell_voxels);
  g.segments_ms = laps.Lap();
  return g;
}

ObjectsStepResult RunObjectsStep(const VoxelMap& map, const std::vector<std::string>& label_names,
                                 const LabelClouds& labels, const std::vector<SupportPoint>& support,
                                 const std::vector<Eigen::Isometry3d>& poses_T_W_C, const Intrinsics& intrinsics,
                                 const ObjectsStepConfig& config, const DetectionFootprints* footprints,
                                 const MapGeometry* geometry) {
  Validate(config);
  ObjectsStepResult r;
  if (config.skip) return r;
  r.ran = true;
  Stopwatch laps;
  // The labels by geometric segments (methods whose labels come from support
  // points), without the floor, walls and ceiling that join every object.
  if (config.refine.mode == RefineMode::kNone) {
    r.refine_note = "--refine none";
  } else if (support.empty()) {
    r.refine_note = "the method has no posts to vote with";
  } else {
    // Found here, or beforehand (while the method finished).
    std::optional<MapGeometry> found;
    if (!geometry) found = FindMapGeometry(map, config);
    const MapGeometry& g = geometry ? *geometry : *found;
    r.planes = g.planes.planes.size();
    r.voxels_on_planes = g.planes.voxels_on_planes;
    r.planes_ms = g.planes_ms;
    r.segments_ms = g.segments_ms;
    laps.Lap();
    r.refined_clouds = RefineBySegments(map, labels, g.planes, g.segments, support, config.refine, &r.refine);
    r.refined = true;
    r.refine_ms = laps.Lap();
  }
  // The instances of the final labels.
  ObjectConfig objects = config.objects;
  if (!config.expect.empty()) objects.expect = ParseExpect(config.expect);
  r.objects = ExtractObjects(map, r.refined_clouds ? *r.refined_clouds : labels, label_names, support, objects,
                             footprints, &r.boxes);
  // An object merged across look-alike labels takes its voxels' labels
  // along, when the labels are refined (--refine none keeps the labels
  // point by point; the objects are merged all the same).
  if (r.refined && r.boxes.look_alikes > 0) r.refined_clouds = LabelsOfObjects(map, *r.refined_clouds, r.objects);
  AddViewingFrames(r.objects, poses_T_W_C, intrinsics, objects);
  r.objects_ms = laps.Lap();
  return r;
}

ObjectsStepResult RunObjectsStep(const VoxelMap& map, LabelingMethod& method,
                                 const std::vector<Eigen::Isometry3d>& poses_T_W_C, const Intrinsics& intrinsics,
                                 const ObjectsStepConfig& config, const MapGeometry* geometry) {
  ObjectsStepResult r = RunObjectsStep(map, method.label_names(), method.label_clouds(), method.Support(),
                                       poses_T_W_C, intrinsics, config, method.Footprints(), geometry);
  if (r.refined_clouds) {
    method.ReplaceLabelClouds(std::move(*r.refined_clouds));
    r.refined_clouds.reset();
  }
  return r;
}

namespace {

std::vector<int> CountPerLabel(const std::vector<MapObject>& objects, size_t labels) {
  std::vector<int> count(labels, 0);
  for (const MapObject& o : objects) ++count[o.label];
  return count;
}

}  // namespace

std::string DescribeObjects(const ObjectsStepResult& r, const std::vector<std::string>& label_names) {
  const std::vector<int> count = CountPerLabel(r.objects, label_names.size());
  std::string per_label;
  for (size_t l = 0; l < count.size(); ++l) {
    if (count[l]) per_label += (per_label.empty() ? "" : ", ") + std::to_string(count[l]) + " " + label_names[l];
  }
  return std::to_string(r.objects.size()) + " (" + (per_label.empty() ? "none" : per_label) + "); " +
         std::to_string(r.planes) + " dominant planes; labels " +
         (r.refined ? "refined by segments" : "not refined: " + r.refine_note);
}

nlohmann::json ObjectsSummary(const ObjectsStepResult& r, const std::vector<std::string>& label_names) {
  const std::vector<int> count = CountPerLabel(r.objects, label_names.size());
  nlohmann::json per_label = nlohmann::json::object();
  for (size_t l = 0; l < label_names.size(); ++l) per_label[label_names[l]] = count[l];
  nlohmann::json j = {{"ran", r.ran},
                      {"objects", r.objects.size()},
                      {"per_label", per_label},
                      {"dominant_planes", r.planes},
                      {"voxels_on_planes", r.voxels_on_planes},
                      {"refined", r.refined},
                      {"boxes",
                       {{"joined", r.boxes.joined},
                        {"dropped", r.boxes.dropped},
                        {"split", r.boxes.split},
                        {"look_alikes", r.boxes.look_alikes}}},
                      {"time_ms", {{"planes", r.planes_ms}, {"segments", r.segments_ms}, {"refine", r.refine_ms},
                                   {"objects", r.objects_ms}}}};
  if (r.refined) {
    j["refinement"] = {{"segments", r.refine.segments},
                       {"labeled_voxels_before", r.refine.voxels_before},
                       {"labeled_voxels_after", r.refine.voxels_after},
                       {"plane_voxels_kept", r.refine.plane_voxels_kept},
                       {"floor_voxels_cleared", r.refine.floor_voxels_cleared}};
  } else {
    j["refinement"] = {{"skipped", r.refine_note}};
  }
  return j;
}

}  // namespace semap
