// The objects step of a run, after the labeling method's Finish: with
// --refine segments (methods with support points: posts) the dominant
// planes, the geometric segments of the rest and the refinement of the
// labels by those segments; then the object instances of the final labels. Reads top to bottom as the stages
// run; the method's label clouds are replaced by the refined ones.
#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "semap/io/camera.hpp"
#include "semap/mapping/labeling_method.hpp"
#include "semap/objects/dominant_planes.hpp"
#include "semap/objects/label_refinement.hpp"
#include "semap/objects/map_objects.hpp"
#include "semap/objects/voxel_components.hpp"

namespace semap {

struct ObjectsStepConfig {
  bool skip = false;            ///< no planes, no refinement, no objects (--no-objects)
  PlaneConfig planes;
  RefineConfig refine;
  ObjectConfig objects;
  std::string expect;           ///< "chair=4,desk=3": sets objects.expect (--expect)
  int segment_cell_voxels = 3;  ///< connectivity cell of the geometric segments [voxels]
};

/// Throws UsageError naming the flag.
void Validate(const ObjectsStepConfig& config);

/// What the refinement needs of the map's geometry alone (not of its
/// labels): the dominant planes and the connected segments of the voxels on
/// none. It may be found while the labeling method finishes.
struct MapGeometry {
  DominantPlanes planes;
  VoxelComponents segments;
  double planes_ms = 0, segments_ms = 0;  ///< [ms]; planes_ms includes finding the map's cells
};

/// Whether the step refines labels by geometry for the method `method_name`
/// (--method): it has support points to vote with and --refine is not none.
bool NeedsGeometry(const ObjectsStepConfig& config, const std::string& method_name);

MapGeometry FindMapGeometry(const VoxelMap& map, const ObjectsStepConfig& config);

struct ObjectsStepResult {
  bool ran = false;
  size_t planes = 0, voxels_on_planes = 0;
  bool refined = false;            ///< the labels were replaced by the refined ones
  std::string refine_note;         ///< why not, when not
  RefineReport refine;
  std::vector<MapObject> objects;
  BoxJoinReport boxes;             ///< what the detector boxes joined, dropped and split
  std::optional<LabelClouds> refined_clouds;  ///< the refined labels (the overload on labels only)
  double planes_ms = 0, segments_ms = 0, refine_ms = 0, objects_ms = 0;
};

/// Runs the step on a finished run's map and method (see the top).
/// `poses_T_W_C` are the integrated frames' poses, for each object's frames.
/// `geometry` (may be null): FindMapGeometry() of this map and config,
/// found beforehand.
ObjectsStepResult RunObjectsStep(const VoxelMap& map, LabelingMethod& method,
                                 const std::vector<Eigen::Isometry3d>& poses_T_W_C, const Intrinsics& intrinsics,
                                 const ObjectsStepConfig& config, const MapGeometry* geometry = nullptr);

/// The same on labels held outside a method (`semap objects` on a saved map):
/// the refined labels, when refined, are returned in `refined_clouds`.
/// `footprints` (may be null): the boxes' beam ends, which join the pieces
/// the same boxes reached.
ObjectsStepResult RunObjectsStep(const VoxelMap& map, const std::vector<std::string>& label_names,
                                 const LabelClouds& labels, const std::vector<SupportPoint>& support,
                                 const std::vector<Eigen::Isometry3d>& poses_T_W_C, const Intrinsics& intrinsics,
                                 const ObjectsStepConfig& config, const DetectionFootprints* footprints = nullptr,
                                 const MapGeometry* geometry = nullptr);

/// One line of the step's figures for the CLI to print: "5 (3 chair, 2 desk);
/// 4 dominant planes; labels refined by segments" (or why not refined).
std::string DescribeObjects(const ObjectsStepResult& r, const std::vector<std::string>& label_names);

/// summary.json's "objects" block of a step that ran: objects in all and per
/// label, dominant planes, whether the labels were refined and the
/// refinement's figures (or why not), what the detector boxes did to the
/// pieces ("boxes": joined, dropped, split), and the stages' times under "time_ms"
/// (planes, segments, refine, objects) [ms].
nlohmann::json ObjectsSummary(const ObjectsStepResult& r, const std::vector<std::string>& label_names);

}  // namespace semap
