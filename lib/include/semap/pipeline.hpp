// The mapping pipeline of `semap map`: every frame is loaded, back-projected,
// placed in the world frame W, integrated into the voxel map, and updates the
// label clouds (hysteresis method, Escalona et al.). ProcessFrame() is the
// per-frame step; MapSequence() runs it over a whole sequence.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "semap/hysteresis.hpp"
#include "semap/label_clouds.hpp"
#include "semap/labels.hpp"
#include "semap/rgbd.hpp"
#include "semap/sequence.hpp"
#include "semap/trajectory.hpp"
#include "semap/voxel_map.hpp"

namespace semap {

struct MapConfig {
  double voxel_m = 0.01;          ///< voxel size of the map and label clouds [m]
  double max_dt_s = 0.02;         ///< label/pose/frame time matching window [s]
  BackProjectConfig cloud;        ///< depth to cloud
  PreselectConfig preselect;      ///< label preselection (Sec. III-B)
  HysteresisConfig hysteresis;    ///< Th1/Th2 and cropping (Algorithm 1)
};

/// Throws UsageError naming the flag.
void Validate(const MapConfig& config);

/// What one frame did.
struct FrameReport {
  double timestamp = 0.0;         ///< [s]
  size_t points = 0;              ///< back-projected points
  size_t voxels = 0;              ///< voxels the frame touched
  int labels_added = 0;           ///< labels whose cloud received the frame
  int labels_cropped = 0;         ///< labels whose cloud was cropped
  size_t points_cropped = 0;      ///< label-cloud voxels removed
  double cloud_ms = 0.0, integrate_ms = 0.0, labels_ms = 0.0;
};

/// Per-label counters over the sequence.
struct LabelStats {
  int frames_added = 0;
  int crops = 0;
  int cycles = 0;                 ///< cycles opened
};

/// The state of a mapping run: the voxel map of everything seen and the
/// label clouds over it.
class HysteresisMapper {
 public:
  HysteresisMapper(const Intrinsics& intrinsics, const MapConfig& config, int num_labels);

  /// One frame: `probabilities` are the frame's normalized probabilities of
  /// the selected labels; T_W_C places the camera in the world.
  FrameReport ProcessFrame(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C,
                           const Eigen::VectorXf& probabilities);

  const VoxelMap& map() const { return map_; }
  const LabelClouds& label_clouds() const { return labels_; }
  const std::vector<LabelStats>& label_stats() const { return stats_; }
  /// Whether each label's cycle is open after the last frame.
  const std::vector<bool>& cycle_open() const { return open_; }

 private:
  Intrinsics intrinsics_;
  MapConfig config_;
  VoxelMap map_;
  LabelClouds labels_;
  std::vector<bool> open_;
  std::vector<LabelStats> stats_;
  ColorCloud points_C_, points_W_;  // reused buffers
  std::vector<uint32_t> touched_;
};

/// Where the poses come from.
struct PoseOptions {
  std::string source = "groundtruth";  ///< "groundtruth" or a TUM trajectory file
};

/// One row of profile.csv.
struct ProfileRow {
  double timestamp = 0.0;
  Eigen::VectorXf probabilities;  ///< normalized, selected labels
  std::vector<bool> open;         ///< cycle open after the frame
};

struct MapResult {
  std::vector<std::string> label_names;  ///< selected labels
  std::vector<LabelSummary> ranking;     ///< labels_selected.csv (Table I)
  std::vector<ProfileRow> profile;
  Trajectory poses;                      ///< poses used, integrated frames
  int frames_total = 0;                  ///< associated color+depth frames
  int frames_integrated = 0;
  int frames_without_pose = 0;           ///< outside the trajectory: skipped
  int unmatched_color = 0;               ///< color images without depth
  double decode_wait_ms = 0.0;           ///< time the pipeline waited for decoding
  double cloud_ms = 0.0, integrate_ms = 0.0, labels_ms = 0.0, total_ms = 0.0;
};

/// Runs the hysteresis method over `sequence` with its labels.csv. `progress`
/// (may be empty) is called after each frame with (done, total). The mapper
/// keeps the final state for output writing.
MapResult MapSequence(const Sequence& sequence, const std::string& labels_path, const PoseOptions& poses,
                      const MapConfig& config, std::unique_ptr<HysteresisMapper>& mapper,
                      const std::function<void(int, int)>& progress = {});

}  // namespace semap
