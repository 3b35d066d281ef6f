// Object instances of a labeled map: each label's voxels split into
// connected components (voxel_components.hpp: parts more than two cells
// apart are separate), joined where their support points (posts) lie within
// post_merge_m of each other (the distance rule of the posts paper), where
// one stands on another (stacked pieces) and where the same detector boxes
// reached them (ObjectConfig::box_share), or into
// the expected number of instances by k-means (OpenCV) when the user gives
// it; instances under min_points are dropped. Each object gets its boxes,
// the support points (posts) inside it and the frames that saw it. Frames:
// world W of the map; boxes in metres.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "semap/io/camera.hpp"
#include "semap/io/object_records.hpp"
#include "semap/mapping/detection_footprints.hpp"
#include "semap/mapping/label_clouds.hpp"
#include "semap/mapping/labeling_method.hpp"

namespace semap {

struct ObjectConfig {
  int threads = 2;                     ///< labels taken in parallel (--threads) [-]
  int min_points = 300;                ///< smaller components are no object [voxels] (--min-object-points)
  /// An object whose support points' mean detector score is below this is
  /// no object (objects without support points are kept) [0, 1] (--min-object-score)
  double min_score = 0.4;
  int cell_voxels = 3;                 ///< connectivity cell (two cells bridge a gap of up to 2 cells) [voxels]
  std::map<std::string, int> expect;   ///< label -> expected instances: k-means (--expect chair=4,desk=3)
  double max_view_depth_m = 6.0;       ///< a frame saw an object when its centroid is in view this near [m]
  /// A voxel counts in its object's centroid when at least this many depth
  /// samples fell into it (fewer: depth noise off the surface); an object
  /// with fewer than 10 such voxels takes all of them. semap map and semap
  /// objects set it to the run's --min-voxel-samples threshold; 0 = every
  /// voxel [samples]
  uint32_t centroid_min_samples = 0;
  /// With support points (posts): posts of a label closer than this are one
  /// object, and so are the voxel components that hold them; components
  /// without a post are no object [m] (--object-merge)
  double post_merge_m = 0.05;
  /// Pieces of a label stacked one over the other are one object: their
  /// footprints (cells of stack_cell_m seen from above) share stack_overlap
  /// of the smaller one and their heights are at most stack_gap_m apart (a
  /// chair's seat 0.4 m over its base, whose column the seat hides) [m], [-]
  double stack_gap_m = 0.5;
  double stack_overlap = 0.3;
  double stack_cell_m = 0.1;
  /// With detection footprints: two pieces of a label are one object when
  /// at least this share of the boxes that reached the one (of the two, the
  /// one fewer boxes reached) reached the other too, each with
  /// box_min_ends beam ends, unless two boxes of one frame each reached one
  /// of them mostly; a piece that boxes reached but none mostly is no
  /// object; 0 = off. 0.4 (0.5 before): a desk seen on both sides of the
  /// chair before it, 4 of the 9 boxes that reached the one reaching the
  /// other (scripts/bench_instances.sh) [-] (--object-box-share)
  double box_share = 0.4;
  int box_min_ends = 2;
  /// With detection footprints: two objects of two labels that no frame's
  /// boxes reached both of, one lying this share inside the other's box (or
  /// reached, both, by two boxes of the other's label), are one object under
  /// look-alike labels (a detector names one box per object and frame, and
  /// some frames call a file cabinet a door): merged, of the label whose
  /// boxes reached it in more frames; 0 = off [-] (--object-look-alike)
  double look_alike_share = 0.5;
  /// A piece that, in two frames, two boxes reached mostly with their ends'
  /// means this far apart holds two objects (and so on): split by k-means;
  /// and so are pieces that one frame's boxes keep apart so but that the
  /// stacking joined (box_instances.hpp, ObjectsPerGroupByApartPieces);
  /// 0 = off [m] (--object-split)
  double split_m = 0.5;
};

/// Throws UsageError naming the flag.
void Validate(const ObjectConfig& config);

/// "chair=4,desk=3" -> {chair: 4, desk: 3}; throws UsageError("--expect").
std::map<std::string, int> ParseExpect(const std::string& text);

struct MapObject {
  int id = 0;                                  ///< 1, 2, ... over the whole map
  int label = 0;                               ///< index into the label names
  /// The centroid of its surface: each voxel weighted by 1 / its object's
  /// voxels in the 3^3 cells of 2^3 voxels around its cell (a surface
  /// thickened by depth noise counts by its area) [m]
  Eigen::Vector3f centroid_W = Eigen::Vector3f::Zero();
  Eigen::Vector3f aabb_min_W = Eigen::Vector3f::Zero(), aabb_max_W = Eigen::Vector3f::Zero();
  OrientedBox obb;                             ///< along the principal axes of its voxels
  std::vector<uint32_t> voxels;                ///< map voxels
  std::vector<int> frames;                     ///< indices of the frames that saw it
  double score = -1;                           ///< mean score of its support points; -1 = none
  std::vector<uint32_t> support;               ///< ids of its support points (posts.csv rows)
};

/// What the detector boxes did to the pieces (summary.json "objects").
struct BoxJoinReport {
  int joined = 0;   ///< pieces joined into another by the boxes that reached both
  int dropped = 0;  ///< (joined) pieces that boxes reached but none mostly
  int split = 0;    ///< pieces split in two or more by the boxes of a frame
  int look_alikes = 0;  ///< objects merged into one of a look-alike label (ObjectConfig::look_alike_share)
};

/// The objects of `clouds` over `map`, label by label, ids in that order.
/// Support points are assigned to the object that holds their voxel.
/// `footprints` (label indices of label_names; may be null) join the pieces
/// that the same boxes reached (ObjectConfig::box_share).
std::vector<MapObject> ExtractObjects(const VoxelMap& map, const LabelClouds& clouds,
                                      const std::vector<std::string>& label_names,
                                      const std::vector<SupportPoint>& support, const ObjectConfig& config = {},
                                      const DetectionFootprints* footprints = nullptr,
                                      BoxJoinReport* report = nullptr);

/// Sets each object's frames: those whose camera T_W_C (poses[f]) sees its
/// centroid inside the image, in front and within max_view_depth_m
/// (occlusion is not checked).
void AddViewingFrames(std::vector<MapObject>& objects, const std::vector<Eigen::Isometry3d>& poses_T_W_C,
                      const Intrinsics& intrinsics, const ObjectConfig& config = {});

}  // namespace semap
