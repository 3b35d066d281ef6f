// The mapping pipeline of `semap map`. Per frame: place the camera in the
// world frame W (given pose, or ICP registration), back-project the depth,
// integrate it into the voxel map, then update the labels of the chosen
// method: the hysteresis label clouds (Escalona et al.) or the posts of the
// detector boxes (posts method). Mapper::ProcessFrame() is that step;
// MapSequence() runs it over a sequence, with decoding and ICP registration
// in their own pipeline stages (threads) ahead of it.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "semap/io/detections.hpp"
#include "semap/mapping/hysteresis.hpp"
#include "semap/mapping/influence.hpp"
#include "semap/mapping/label_clouds.hpp"
#include "semap/io/labels.hpp"
#include "semap/mapping/posts.hpp"
#include "semap/registration/tracker.hpp"
#include "semap/io/rgbd.hpp"
#include "semap/io/sequence.hpp"
#include "semap/io/trajectory.hpp"
#include "semap/mapping/voxel_map.hpp"

namespace semap {

enum class MapMethod {
  kHysteresis,  ///< per-frame classifier labels, label clouds (Escalona et al.)
  kPosts,       ///< detector boxes, posts and influence (posts paper)
};
MapMethod ParseMapMethod(const std::string& name);  ///< "hysteresis" | "posts"
const char* ToString(MapMethod method);

struct MapConfig {
  MapMethod method = MapMethod::kHysteresis;
  double voxel_m = 0.01;          ///< voxel size of the map and label clouds [m]
  double max_dt_s = 0.02;         ///< label/detection/pose time matching window [s]
  BackProjectConfig cloud;        ///< depth to cloud
  PreselectConfig preselect;      ///< hysteresis: label preselection (Sec. III-B)
  HysteresisConfig hysteresis;    ///< hysteresis: Th1/Th2 and cropping (Algorithm 1)
  PostsConfig posts;              ///< posts: beams, merging, decay, influence
};

/// Throws UsageError naming the flag.
void Validate(const MapConfig& config);

/// Where the camera poses come from.
struct PoseConfig {
  std::string source = "icp";     ///< "icp", "groundtruth", or a TUM trajectory file
  std::string init_poses;         ///< icp: TUM trajectory used as the motion prior ("" = constant velocity)
  bool integrate_failed = false;  ///< icp: integrate frames whose registration failed
  RegistrationConfig registration;
};

/// What one frame brings besides its images.
struct FrameInputs {
  std::optional<Eigen::Isometry3d> T_W_C;          ///< known pose (ground truth or a file)
  std::optional<FrameRegistration> registration;   ///< or the frame's ICP registration
  std::optional<Eigen::Isometry3d> prior_T_W_C;    ///< ICP motion prior (--init-poses)
  const Eigen::VectorXf* probabilities = nullptr;  ///< hysteresis: normalized, selected labels
  const std::vector<BoxDetection>* detections = nullptr;  ///< posts: the frame's boxes
};

/// What one frame did.
struct FrameReport {
  double timestamp = 0.0;          ///< [s]
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  bool integrated = false;         ///< false: registration failed and the frame was skipped
  std::optional<FrameRegistration> registration;  ///< when registered with ICP
  size_t points = 0;               ///< back-projected points
  size_t voxels = 0;               ///< voxels the frame touched
  int labels_added = 0;            ///< hysteresis: labels whose cloud received the frame
  int labels_cropped = 0;          ///< hysteresis: labels whose cloud was cropped
  size_t points_cropped = 0;       ///< hysteresis: label-cloud voxels removed
  PostsReport posts;               ///< posts: beams, posts placed, merged, ...
  double register_ms = 0, cloud_ms = 0, integrate_ms = 0, labels_ms = 0, posts_ms = 0;
};

/// Per-label counters over the sequence (hysteresis).
struct LabelStats {
  int frames_added = 0;
  int crops = 0;
  int cycles = 0;                  ///< cycles opened
};

/// The state of a mapping run: the voxel map of everything integrated and
/// the label clouds or posts over it.
class Mapper {
 public:
  /// `label_names`: the selected labels (hysteresis); ignored by posts, whose
  /// labels come from the detections.
  Mapper(const Intrinsics& intrinsics, const MapConfig& config, const PoseConfig& poses,
         std::vector<std::string> label_names);

  FrameReport ProcessFrame(const RgbdImage& frame, const FrameInputs& inputs);

  /// Posts: labels every map voxel by post influence (Sec. IV-C) into the
  /// label clouds. Hysteresis: nothing. Call once after the last frame.
  void Finish();

  const VoxelMap& map() const { return map_; }
  const LabelClouds& label_clouds() const { return labels_; }
  const std::vector<std::string>& label_names() const { return label_names_; }
  const std::vector<LabelStats>& label_stats() const { return stats_; }
  /// Whether each label's cycle is open after the last frame (hysteresis).
  const std::vector<bool>& cycle_open() const { return open_; }
  /// The posts (posts method), else nullptr.
  const PostMap* posts() const { return posts_.get(); }
  /// Posts: map voxels labeled / left unlabeled by Finish().
  size_t points_labeled() const { return points_labeled_; }
  size_t points_unlabeled() const { return points_unlabeled_; }

 private:
  Eigen::Isometry3d Localize(const FrameInputs& inputs, FrameReport& report) const;
  void UpdateLabelClouds(const Eigen::VectorXf& probabilities, const Eigen::Isometry3f& T_W_C,
                         FrameReport& report);

  Intrinsics intrinsics_;
  MapConfig config_;
  PoseConfig poses_;
  VoxelMap map_;
  std::vector<std::string> label_names_;
  LabelClouds labels_;
  std::vector<bool> open_;
  std::vector<LabelStats> stats_;
  std::unique_ptr<PostMap> posts_;
  size_t points_labeled_ = 0, points_unlabeled_ = 0;
  WorldCloud cloud_;  // reused buffer
  std::vector<uint32_t> touched_;
};

/// Input files of a run.
struct MapInputs {
  std::string labels_path;      ///< hysteresis: labels.csv
  std::string detections_path;  ///< posts: detections.csv
};

/// One row of profile.csv (hysteresis).
struct ProfileRow {
  double timestamp = 0.0;
  Eigen::VectorXf probabilities;  ///< normalized, selected labels
  std::vector<bool> open;         ///< cycle open after the frame
};

struct MapResult {
  Intrinsics intrinsics;                   ///< the camera used
  std::string intrinsics_source;           ///< where it came from (camera.yaml, a preset, flags)
  std::vector<LabelSummary> ranking;       ///< hysteresis: labels_selected.csv (Table I)
  std::vector<ProfileRow> profile;         ///< hysteresis: profile.csv
  std::vector<FrameRegistration> registration;  ///< icp: registration.csv
  Trajectory poses;                        ///< poses of the integrated frames
  PostsReport posts;                       ///< posts: totals
  int frames_total = 0;                    ///< associated color+depth frames
  int frames_integrated = 0;
  int frames_without_pose = 0;             ///< outside the given trajectory: skipped
  int frames_failed_registration = 0;      ///< icp: fell back to the prior
  int frames_skipped_failed = 0;           ///< icp: failed and not integrated
  int unmatched_color = 0;                 ///< color images without depth
  int unmatched_detections = 0;            ///< posts: rows matching no frame
  double stage_wait_ms = 0.0;              ///< time integration waited for decoding and registration
  double register_ms = 0, cloud_ms = 0, integrate_ms = 0, labels_ms = 0, posts_ms = 0, finish_ms = 0;
  double total_ms = 0.0;
};

/// Runs the pipeline over `sequence`. `progress` (may be empty) is called
/// after each frame with (done, total). `mapper` keeps the final state for
/// writing the outputs.
MapResult MapSequence(const Sequence& sequence, const MapInputs& inputs, const PoseConfig& poses,
                      const MapConfig& config, std::unique_ptr<Mapper>& mapper,
                      const std::function<void(int, int)>& progress = {});

}  // namespace semap
