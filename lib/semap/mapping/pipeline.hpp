// The mapping pipeline of `semap map`. Per frame: take the resolved camera
// pose (given, or registered by ICP), back-project the depth into the world
// frame W, integrate it into the voxel map and update the labeling method
// (hysteresis label clouds or posts). Mapper::ProcessFrame() is that step;
// MapSequence() runs it over a sequence, with decoding and ICP registration
// in their own pipeline stages (threads) ahead of it.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "semap/io/rgbd.hpp"
#include "semap/io/sequence.hpp"
#include "semap/io/trajectory.hpp"
#include "semap/mapping/frame_labels.hpp"
#include "semap/mapping/hysteresis.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/mapping/labeling_method.hpp"
#include "semap/mapping/post_map.hpp"
#include "semap/mapping/voxel_map.hpp"
#include "semap/registration/tracker.hpp"

namespace semap {

struct MapConfig {
  std::string method = "hysteresis";  ///< a labeling method of LabelingMethods()
  double voxel_m = 0.01;          ///< voxel size of the map and label clouds [m]
  /// A point whose voxel is empty joins an existing voxel on its viewing ray
  /// within this many sigma of the sensor's depth noise (VoxelMap::Insert);
  /// 0 = every point into the voxel it falls in [sigma]
  double noise_merge_sigmas = 0.0;
  double max_dt_s = 0.02;         ///< label/detection/pose time matching window [s]
  int threads = 2;                ///< worker threads of the parallel steps (influence labeling, ray search)
  BackProjectConfig cloud;        ///< depth to cloud
  PreselectConfig preselect;      ///< hysteresis: label preselection (Sec. III-B)
  HysteresisConfig hysteresis;    ///< hysteresis: Th1/Th2 and cropping (Algorithm 1)
  PostsConfig posts;              ///< posts: beams, merging, decay, influence
  bool no_plots = false;          ///< skip profile.png and topdown.png
  CloudFormats formats;           ///< labels/<label> and map: .pcd, .ply or both (--formats)
};

/// Throws UsageError naming the flag.
void Validate(const MapConfig& config);

/// "tx ty tz qx qy qz qw" as T_W_C; throws UsageError("--initial-pose") on
/// text that is not seven finite numbers, or not a pose (PoseFromValues).
Eigen::Isometry3d ParsePoseText(const std::string& text);

/// Where the camera poses come from.
struct PoseConfig {
  std::string source = "icp";     ///< "icp", "groundtruth", or a TUM trajectory file
  std::string init_poses;         ///< icp: TUM trajectory used as the motion prior ("" = constant velocity)
  /// icp: the first camera's pose, which fixes the map's world frame:
  /// "identity", "groundtruth" (the sequence's pose at the first frame) or
  /// "tx ty tz qx qy qz qw" (camera to world, m and a unit quaternion)
  std::string initial_pose = "identity";
  bool integrate_failed = false;  ///< icp: integrate frames whose registration failed
  RegistrationConfig registration;
};

/// Throws UsageError naming the flag (icp: the registration settings and
/// --initial-pose).
void Validate(const PoseConfig& poses);

/// Wall time of each stage [ms], per frame or summed over a run.
struct StageTimes {
  double wait_ms = 0;       ///< integration waiting for decoding and registration
  double register_ms = 0;   ///< ICP (in its own stage, overlapping the others)
  double cloud_ms = 0;      ///< back-projection (with given poses in its own stage, overlapping the others)
  double integrate_ms = 0;  ///< voxel map insertion
  double labels_ms = 0;     ///< the labeling method's frame update
  double finish_ms = 0;     ///< the labeling method's finish (posts: influence labeling)
  double network_ms = 0;    ///< an inline detector (in its own stage, overlapping the others)
  StageTimes& operator+=(const StageTimes& o);
};

/// What one frame did.
struct FrameReport {
  size_t points = 0;  ///< back-projected points
  size_t voxels = 0;  ///< voxels the frame touched
  StageTimes time;
};

/// The state of a mapping run: the voxel map of everything integrated and
/// the labeling method over it.
class Mapper {
 public:
  Mapper(const Intrinsics& intrinsics, const MapConfig& config, std::unique_ptr<LabelingMethod> method);

  /// Integrates one frame at its resolved pose T_W_C and updates the labels.
  FrameReport ProcessFrame(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C, const FrameLabels& labels);
  /// The same with the frame already back-projected by BackProjectFrame()
  /// (another thread may do that while this one integrates earlier frames).
  FrameReport ProcessFrame(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C, const WorldCloud& cloud,
                           const FrameLabels& labels);
  /// The first step of ProcessFrame(): the frame's points placed in the
  /// world. Touches no state of the mapper.
  void BackProjectFrame(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C, WorldCloud& cloud) const;
  /// After the last frame (posts: labels every voxel by influence).
  void Finish();

  const VoxelMap& map() const { return map_; }
  const LabelingMethod& method() const { return *method_; }
  LabelingMethod& method() { return *method_; }

 private:
  Intrinsics intrinsics_;
  BackProjectConfig cloud_config_;
  double noise_merge_sigmas_;
  int threads_;  // of the --noise-merge ray search
  VoxelMap map_;
  std::unique_ptr<LabelingMethod> method_;
  WorldCloud cloud_;               // reused buffers
  std::vector<uint32_t> touched_;
};

/// The figures of a run.
struct MapResult {
  Intrinsics intrinsics;                   ///< the camera used
  std::string intrinsics_source;           ///< where it came from (camera.yaml, a preset, flags)
  std::vector<FrameRegistration> registration;  ///< icp: registration.csv
  Trajectory poses;                        ///< poses of the integrated frames
  int frames_total = 0;                    ///< associated color+depth frames
  int frames_integrated = 0;
  int frames_without_pose = 0;             ///< outside the given trajectory: skipped
  int frames_failed_registration = 0;      ///< icp: fell back to the prior
  int frames_skipped_failed = 0;           ///< icp: failed and not integrated
  int unmatched_color = 0;                 ///< color images without depth
  std::string photometric;                 ///< icp: "on" or "off", resolved from --photometric
  std::string photometric_reason;          ///< icp, --photometric auto: the colour check's verdict
  LoopClosureReport loop_closure;          ///< icp: the pose graph (loops found, corrections)
  bool reintegrated = false;               ///< loops moved the poses: the map was built again from them
  double reintegrate_ms = 0;               ///< that second pass [ms]
  std::vector<DetectionRow> detections;    ///< an inline detector's boxes (for detections.csv)
  bool detected_inline = false;            ///< the detector ran in this run
  StageTimes time;                         ///< summed over the frames
  double total_ms = 0.0;                   ///< the whole run
};

/// A finished run: its final state (for the outputs) and its figures.
struct MapRun {
  Mapper mapper;
  MapResult result;
};

/// Runs the pipeline over `sequence`. `progress` (may be empty) is called
/// after each frame with (done, total). With ICP and loop closure, a run
/// whose loops moved the poses integrates the frames again at the optimized
/// poses (a second pass, reported with total = frames again), so every
/// output comes from the final poses.
///
/// `alongside_finish` (may be empty) is work on the finished map that does
/// not need the labels (the objects step's geometry): it runs on a second
/// thread while the labeling method finishes (posts: the influence
/// labeling, which only reads the map), and MapSequence returns after both
/// (rethrowing what it threw); with --threads 1 after the finish.
MapRun MapSequence(const Sequence& sequence, const MapInputs& inputs, const PoseConfig& poses,
                   const MapConfig& config, const std::function<void(int, int)>& progress = {},
                   const std::function<void(const VoxelMap&)>& alongside_finish = {});

}  // namespace semap
