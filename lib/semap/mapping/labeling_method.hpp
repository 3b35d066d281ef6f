// A labeling method turns the integrated frames of a run into per-label point
// sets over the voxel map: the hysteresis label clouds of Escalona et al.
// (hysteresis_method.hpp) or the posts and their influence (posts_method.hpp).
// The pipeline and the output writer hold one method behind this interface
// and never ask which; a new method is one header/source pair plus one line
// in the table of labeling_methods.cpp.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <utility>
#include <vector>

#include "semap/io/atomic_file.hpp"
#include "semap/io/camera.hpp"
#include "semap/io/rgbd.hpp"
#include "semap/mapping/detection_footprints.hpp"
#include "semap/mapping/frame_labels.hpp"
#include "semap/mapping/label_clouds.hpp"
#include "semap/mapping/voxel_map.hpp"
#include "semap/plots/profile_plot.hpp"

namespace semap {

struct MapConfig;

/// One frame after integration, as a method sees it.
struct IntegratedFrame {
  const RgbdImage& image;
  const Eigen::Isometry3d& T_W_C;          ///< camera in world
  const WorldCloud& cloud;                 ///< its back-projected points in W, its boxes in C and W
  const std::vector<uint32_t>& touched;    ///< map voxels the frame touched
};

/// A labeled point that supports a method's labels (a post of the posts
/// method): the objects step grows objects from them and keeps the labels of
/// removed planes only where they lie.
struct SupportPoint {
  Eigen::Vector3f position_W = Eigen::Vector3f::Zero();  ///< [m]
  int label = 0;                                         ///< index into label_names()
  float score = 0.0f;                                    ///< mean detector score [0, 1]
  uint32_t id = 0;                                       ///< the method's own id (a post's row in posts.csv)
  uint32_t frame = 0;                                    ///< the last frame that placed or merged it
};

class LabelingMethod {
 public:
  virtual ~LabelingMethod() = default;

  /// Updates the labels with one frame whose points are already in `map`.
  virtual void AddFrame(const IntegratedFrame& frame, const FrameLabels& labels, const VoxelMap& map) = 0;
  /// After the last frame (posts: labels every map voxel by influence).
  virtual void Finish(const VoxelMap& map) = 0;

  /// The labels; label l's points are label_clouds() member voxels of the map.
  virtual const std::vector<std::string>& label_names() const = 0;
  virtual const LabelClouds& label_clouds() const = 0;

  /// Replaces the labels (the objects step's refinement); `clouds` has one
  /// cloud per label of label_names(), over the same map.
  virtual void ReplaceLabelClouds(LabelClouds clouds) = 0;
  /// The points that support the labels (posts); none for a method without.
  virtual std::vector<SupportPoint> Support() const { return {}; }
  /// Where each detector box's beams ended (label indices of label_names()); null when the method casts none.
  virtual const DetectionFootprints* Footprints() const { return nullptr; }

  /// Writes the method's own files into `out` (labels_selected.csv, posts.pcd, ...).
  virtual void WriteFiles(const OutputDir& out) const = 0;
  /// Adds the method's figures to summary.json: its own section and per-label
  /// fields of `labels[l]`.
  virtual void Summarize(nlohmann::json& summary, nlohmann::json& labels) const = 0;
  /// One line of figures for the CLI to print ("" for none).
  virtual std::string Describe() const = 0;
  /// The method's own stage times for summary.json's time_ms (name -> ms);
  /// kept apart from Summarize, whose blocks are the same in every run.
  virtual std::vector<std::pair<std::string, double>> Timings() const { return {}; }
  /// The method's per-frame figures for profile.png (hysteresis: each label's
  /// probability, Th1/Th2 and its open cycles; posts: detections per label).
  virtual ProfileData Profile() const { return {}; }
};

/// What a method is built from: the camera, the configuration and the
/// sequence's network outputs (read by ReadSequenceLabels).
struct MethodContext {
  const Intrinsics& intrinsics;
  const MapConfig& config;
  const SequenceLabels& labels;
};

/// A registered labeling method.
struct LabelingMethodInfo {
  const char* name;       ///< value of --method
  LabelSource source;     ///< which network output it reads
  std::unique_ptr<LabelingMethod> (*make)(const MethodContext& context);
  bool has_support;       ///< keeps support points (posts) that label refinement votes with
};

/// The registered methods, in --help order.
const std::vector<LabelingMethodInfo>& LabelingMethods();
/// The method named `name`; throws UsageError("--method", ...) naming the choices.
const LabelingMethodInfo& FindLabelingMethod(const std::string& name);

}  // namespace semap
