#include "semap/pipeline.hpp"

#include <pcl/common/transforms.h>

#include <chrono>

#include "semap/error.hpp"
#include "semap/prefetch.hpp"

namespace semap {

namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

void Validate(const MapConfig& config) {
  if (!(config.voxel_m > 0.0005 && config.voxel_m < 10)) throw UsageError("--voxel", "must be in (0.0005, 10) m");
  if (!(config.max_dt_s >= 0)) throw UsageError("--max-dt", "must be >= 0 s");
  Validate(config.cloud);
  Validate(config.preselect);
  Validate(config.hysteresis);
}

HysteresisMapper::HysteresisMapper(const Intrinsics& intrinsics, const MapConfig& config, int num_labels)
    : intrinsics_(intrinsics),
      config_(config),
      map_(config.voxel_m),
      labels_(num_labels),
      open_(static_cast<size_t>(num_labels), false),
      stats_(static_cast<size_t>(num_labels)) {}

FrameReport HysteresisMapper::ProcessFrame(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C,
                                           const Eigen::VectorXf& probabilities) {
  FrameReport report;
  report.timestamp = frame.timestamp;

  // Depth to cloud in the camera frame (Sec. III-A).
  auto start = Clock::now();
  BackProject(frame.depth, frame.color, intrinsics_, config_.cloud, points_C_);
  report.points = points_C_.size();
  report.cloud_ms = MsSince(start);

  // Register into the world frame and integrate into the voxel map.
  start = Clock::now();
  const Eigen::Isometry3f T_W_C_f = T_W_C.cast<float>();
  pcl::transformPointCloud(points_C_, points_W_, T_W_C_f.matrix());
  map_.Insert(points_W_, &touched_);
  report.voxels = touched_.size();
  report.integrate_ms = MsSince(start);

  // Hysteresis per label (Algorithm 1): add the frame or collect crops.
  start = Clock::now();
  std::vector<int> to_crop;
  for (int l = 0; l < labels_.num_labels(); ++l) {
    bool open = open_[l];
    const LabelAction action = StepHysteresis(open, probabilities[l], config_.hysteresis);
    if (open && !open_[l]) ++stats_[l].cycles;
    open_[l] = open;
    if (action == LabelAction::kAdd) {
      labels_.Add(l, touched_, map_);
      ++stats_[l].frames_added;
      ++report.labels_added;
    } else if (action == LabelAction::kCrop) {
      to_crop.push_back(l);
    }
  }

  // Crop the leaving labels with the frame's bounding box (Sec. III-C).
  if (!to_crop.empty()) {
    const CropRegion region = config_.hysteresis.crop == CropBox::kObb
                                  ? BoundingRegion(points_C_, T_W_C_f)
                                  : BoundingRegion(points_W_, Eigen::Isometry3f::Identity());
    report.points_cropped = labels_.Crop(to_crop, region, map_);
    for (int l : to_crop) ++stats_[l].crops;
    report.labels_cropped = static_cast<int>(to_crop.size());
  }
  report.labels_ms = MsSince(start);
  return report;
}

MapResult MapSequence(const Sequence& sequence, const std::string& labels_path, const PoseOptions& poses,
                      const MapConfig& config, std::unique_ptr<HysteresisMapper>& mapper,
                      const std::function<void(int, int)>& progress) {
  Validate(config);
  const auto run_start = Clock::now();
  MapResult result;
  result.frames_total = static_cast<int>(sequence.frames.size());
  result.unmatched_color = sequence.unmatched_color;

  // Labels: read, match to frames, preselect and renormalize (Sec. III-B).
  std::vector<double> frame_times;
  for (const auto& f : sequence.frames) frame_times.push_back(f.timestamp);
  const LabelTable table = MatchLabelsToFrames(ReadLabelsCsv(labels_path), labels_path, frame_times,
                                               sequence.color_timestamps, config.max_dt_s);
  const Preselection selection = Preselect(table, config.preselect);
  result.label_names = selection.names;
  result.ranking = selection.ranking;

  // Poses: ground truth or a trajectory file, interpolated at frame times.
  Trajectory trajectory;
  if (poses.source == "groundtruth") {
    if (!sequence.groundtruth) {
      throw InputError(sequence.dir + "/groundtruth.txt", "missing (needed by --poses groundtruth)");
    }
    trajectory = *sequence.groundtruth;
  } else {
    trajectory = ReadTumTrajectory(poses.source);
  }
  if (trajectory.empty()) throw InputError(poses.source, "trajectory has no poses");
  std::vector<size_t> indices;
  std::vector<Eigen::Isometry3d> T_W_C;
  for (size_t i = 0; i < sequence.frames.size(); ++i) {
    const auto pose = InterpolatePose(trajectory, sequence.frames[i].timestamp, config.max_dt_s);
    if (!pose) {
      ++result.frames_without_pose;
      continue;
    }
    indices.push_back(i);
    T_W_C.push_back(*pose);
  }
  if (indices.empty()) {
    throw InputError(poses.source == "groundtruth" ? sequence.dir + "/groundtruth.txt" : poses.source,
                     "no frame time lies within the trajectory");
  }

  // The per-frame loop; decoding runs ahead on a second thread.
  mapper = std::make_unique<HysteresisMapper>(sequence.intrinsics, config, static_cast<int>(selection.names.size()));
  FramePrefetcher prefetch(sequence.frames, indices, sequence.intrinsics);
  const int total = static_cast<int>(indices.size());
  for (int n = 0; n < total; ++n) {
    auto wait_start = Clock::now();
    std::optional<RgbdImage> frame = prefetch.Next();
    result.decode_wait_ms += MsSince(wait_start);
    if (!frame) throw Error("internal: decoder stopped early");
    const size_t i = indices[n];
    const Eigen::VectorXf p = selection.normalized.row(static_cast<Eigen::Index>(i)).transpose();
    const FrameReport report = mapper->ProcessFrame(*frame, T_W_C[n], p);
    result.cloud_ms += report.cloud_ms;
    result.integrate_ms += report.integrate_ms;
    result.labels_ms += report.labels_ms;
    result.poses.push_back({frame->timestamp, T_W_C[n]});
    result.profile.push_back({frame->timestamp, p, mapper->cycle_open()});
    ++result.frames_integrated;
    if (progress) progress(n + 1, total);
  }
  result.total_ms = MsSince(run_start);
  return result;
}

}  // namespace semap
