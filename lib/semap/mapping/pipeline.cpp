#include "semap/mapping/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "semap/base/error.hpp"
#include "semap/base/async_stage.hpp"

namespace semap {

namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

MapMethod ParseMapMethod(const std::string& name) {
  if (name == "hysteresis") return MapMethod::kHysteresis;
  if (name == "posts") return MapMethod::kPosts;
  throw UsageError("--method", "expected hysteresis or posts, got '" + name + "'");
}

const char* ToString(MapMethod method) { return method == MapMethod::kHysteresis ? "hysteresis" : "posts"; }

void Validate(const MapConfig& config) {
  if (!(config.voxel_m > 0.0005 && config.voxel_m < 10)) throw UsageError("--voxel", "must be in (0.0005, 10) m");
  if (!(config.max_dt_s >= 0)) throw UsageError("--max-dt", "must be >= 0 s");
  Validate(config.cloud);
  Validate(config.preselect);
  Validate(config.hysteresis);
  Validate(config.posts);
}

Mapper::Mapper(const Intrinsics& intrinsics, const MapConfig& config, const PoseConfig& poses,
               std::vector<std::string> label_names)
    : intrinsics_(intrinsics),
      config_(config),
      poses_(poses),
      map_(config.voxel_m),
      label_names_(config.method == MapMethod::kHysteresis ? std::move(label_names) : std::vector<std::string>{}),
      labels_(static_cast<int>(label_names_.size())),
      open_(label_names_.size(), false),
      stats_(label_names_.size()) {
  if (config.method == MapMethod::kPosts) posts_ = std::make_unique<PostMap>(config.posts, config.voxel_m);
}

FrameReport Mapper::ProcessFrame(const RgbdImage& frame, const FrameInputs& inputs) {
  FrameReport report;
  report.timestamp = frame.timestamp;

  // Place the camera in the world: the given pose or the ICP registration.
  const Eigen::Isometry3d T_W_C = Localize(inputs, report);
  if (!report.integrated) return report;

  // Depth to cloud, placed in the world (Escalona et al. Sec. III-A).
  auto start = Clock::now();
  const Eigen::Isometry3f T_W_C_f = T_W_C.cast<float>();
  BackProjectToWorld(frame.depth, frame.color, intrinsics_, config_.cloud, T_W_C_f, cloud_);
  report.points = cloud_.points_W.size();
  report.cloud_ms = MsSince(start);

  // Integrate into the voxel map.
  start = Clock::now();
  map_.Insert(cloud_.points_W, &touched_);
  report.voxels = touched_.size();
  report.integrate_ms = MsSince(start);

  // Hysteresis label clouds (Algorithm 1).
  start = Clock::now();
  if (config_.method == MapMethod::kHysteresis && inputs.probabilities) {
    UpdateLabelClouds(*inputs.probabilities, T_W_C_f, report);
  }
  report.labels_ms = MsSince(start);

  // Posts from the detector boxes (posts paper Sec. IV-B).
  start = Clock::now();
  if (posts_ && inputs.detections) {
    report.posts = posts_->AddFrame(map_, frame, T_W_C, intrinsics_, *inputs.detections);
  }
  report.posts_ms = MsSince(start);
  return report;
}

Eigen::Isometry3d Mapper::Localize(const FrameInputs& inputs, FrameReport& report) const {
  if (inputs.registration) {
    report.registration = inputs.registration;
    report.register_ms = inputs.registration->elapsed_ms;
    // A failed registration keeps the motion prior; by default such a frame
    // is not integrated, so that it cannot smear the label clouds.
    report.integrated = !inputs.registration->fallback || poses_.integrate_failed;
    report.T_W_C = inputs.registration->T_W_C;
  } else {
    report.integrated = inputs.T_W_C.has_value();
    report.T_W_C = inputs.T_W_C.value_or(Eigen::Isometry3d::Identity());
  }
  return report.T_W_C;
}

void Mapper::UpdateLabelClouds(const Eigen::VectorXf& probabilities, const Eigen::Isometry3f& T_W_C,
                               FrameReport& report) {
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
  if (to_crop.empty()) return;
  // Crop the leaving labels with the frame's bounding box (Sec. III-C).
  const CropRegion region = config_.hysteresis.crop == CropBox::kObb
                                ? RegionOf(cloud_.bounds_C, T_W_C)
                                : RegionOf(cloud_.bounds_W, Eigen::Isometry3f::Identity());
  report.points_cropped = labels_.Crop(to_crop, region, map_);
  for (int l : to_crop) ++stats_[l].crops;
  report.labels_cropped = static_cast<int>(to_crop.size());
}

void Mapper::Finish() {
  if (!posts_) return;
  // Every map point takes the label of strongest post influence (Sec. IV-C).
  std::vector<Eigen::Vector3f> points_W(map_.size());
  for (uint32_t v = 0; v < map_.size(); ++v) points_W[v] = map_.Position(v);
  const Labeling labeling = LabelPoints(points_W, *posts_, config_.posts.influence);
  label_names_ = posts_->labels();
  labels_ = LabelClouds(static_cast<int>(label_names_.size()));
  std::vector<std::vector<uint32_t>> members(label_names_.size());
  for (uint32_t v = 0; v < labeling.labels.size(); ++v) {
    if (labeling.labels[v] >= 0) members[labeling.labels[v]].push_back(v);
  }
  for (size_t l = 0; l < members.size(); ++l) labels_.Add(static_cast<int>(l), members[l], map_);
  stats_.assign(label_names_.size(), LabelStats{});
  open_.assign(label_names_.size(), false);
  points_labeled_ = labeling.labeled;
  points_unlabeled_ = map_.size() - labeling.labeled;
}

namespace {

/// The pose source's trajectory (ground truth or a file), or empty for ICP.
Trajectory GivenTrajectory(const Sequence& sequence, const PoseConfig& poses) {
  if (poses.source == "icp") return {};
  if (poses.source == "groundtruth") {
    if (!sequence.groundtruth) {
      throw InputError(sequence.dir + "/groundtruth.txt", "missing (needed by --poses groundtruth)");
    }
    if (sequence.groundtruth->empty()) {
      throw InputError(sequence.dir + "/groundtruth.txt", "has no poses (needed by --poses groundtruth)");
    }
    return *sequence.groundtruth;
  }
  Trajectory trajectory = ReadTumTrajectory(poses.source);
  if (trajectory.empty()) throw InputError(poses.source, "trajectory has no poses");
  return trajectory;
}

/// An empty result is not a success: throws InputError with the reason when
/// no frame was integrated or the map holds no voxel.
void CheckSomethingWasMapped(const Sequence& sequence, const MapConfig& config, const MapResult& result,
                             const VoxelMap& map) {
  if (result.frames_integrated == 0) {
    std::string reason = "no frame was integrated";
    if (result.frames_skipped_failed > 0) {
      const auto failed = std::find_if(result.registration.begin(), result.registration.end(),
                                       [](const FrameRegistration& r) { return !r.failure.empty(); });
      reason += ": registration failed on all " + std::to_string(result.frames_skipped_failed) + " frames" +
                (failed != result.registration.end() ? " (first: " + failed->failure + ")" : "") +
                "; try --poses groundtruth or a TUM file, or --on-icp-failure integrate";
    }
    throw InputError(sequence.dir, reason);
  }
  if (map.empty()) {
    char range[96];
    std::snprintf(range, sizeof range, "%g to %g m", config.cloud.min_depth_m, config.cloud.max_depth_m);
    throw InputError(sequence.dir, "the map is empty: none of the " + std::to_string(result.frames_integrated) +
                                       " integrated frames has a depth reading from " + range +
                                       " (all-zero depth, or a wrong depth_scale?)");
  }
}

}  // namespace

MapResult MapSequence(const Sequence& sequence, const MapInputs& inputs, const PoseConfig& poses,
                      const MapConfig& config, std::unique_ptr<Mapper>& mapper,
                      const std::function<void(int, int)>& progress) {
  Validate(config);
  if (poses.source == "icp") Validate(poses.registration);
  const auto run_start = Clock::now();
  MapResult result;
  result.intrinsics = sequence.intrinsics;
  result.intrinsics_source = sequence.intrinsics_source;
  result.frames_total = static_cast<int>(sequence.frames.size());
  result.unmatched_color = sequence.unmatched_color;
  std::vector<double> frame_times;
  for (const auto& f : sequence.frames) frame_times.push_back(f.timestamp);

  // Labels: hysteresis reads, matches, preselects and renormalizes the
  // classifier's probabilities (Sec. III-B); posts reads the detections.
  Preselection selection;
  std::vector<std::vector<BoxDetection>> detections;
  if (config.method == MapMethod::kHysteresis) {
    const LabelTable table = MatchLabelsToFrames(ReadLabelsCsv(inputs.labels_path), inputs.labels_path, frame_times,
                                                 sequence.color_timestamps, config.max_dt_s);
    selection = Preselect(table, config.preselect);
    result.ranking = selection.ranking;
  } else {
    detections = GroupDetectionsByFrame(ReadDetections(inputs.detections_path, sequence.intrinsics), frame_times,
                                        config.max_dt_s, &result.unmatched_detections);
  }

  // Poses: a given trajectory interpolated at frame times (frames outside it
  // are skipped), or ICP with an optional prior trajectory.
  const Trajectory given = GivenTrajectory(sequence, poses);
  const Trajectory prior = poses.init_poses.empty() ? Trajectory{} : ReadTumTrajectory(poses.init_poses);
  std::vector<size_t> indices;
  std::vector<FrameInputs> frame_inputs;
  for (size_t i = 0; i < sequence.frames.size(); ++i) {
    FrameInputs in;
    if (!given.empty()) {
      in.T_W_C = InterpolatePose(given, frame_times[i], config.max_dt_s);
      if (!in.T_W_C) {
        ++result.frames_without_pose;
        continue;
      }
    }
    if (!prior.empty()) in.prior_T_W_C = InterpolatePose(prior, frame_times[i], config.max_dt_s);
    indices.push_back(i);
    frame_inputs.push_back(in);
  }
  if (indices.empty()) {
    throw InputError(poses.source == "groundtruth" ? sequence.dir + "/groundtruth.txt" : poses.source,
                     "no frame time lies within the trajectory");
  }

  // The per-frame loop. Decoding and ICP registration run ahead in their
  // own stages (threads), so they overlap the integration of earlier frames;
  // each stage keeps frame order, so results do not depend on the threads.
  mapper = std::make_unique<Mapper>(sequence.intrinsics, config, poses, selection.names);
  const int total = static_cast<int>(indices.size());
  AsyncStage<RgbdImage> decode([&, n = 0]() mutable -> std::optional<RgbdImage> {
    if (n == total) return std::nullopt;
    return LoadRgbd(sequence.frames[indices[n++]], sequence.intrinsics);
  });
  std::unique_ptr<Tracker> tracker;
  if (poses.source == "icp") tracker = std::make_unique<Tracker>(sequence.intrinsics, poses.registration);
  struct Localized {
    RgbdImage frame;
    std::optional<FrameRegistration> registration;
  };
  AsyncStage<Localized> localize([&, n = 0]() mutable -> std::optional<Localized> {
    std::optional<RgbdImage> frame = decode.Next();
    if (!frame) return std::nullopt;
    Localized out{std::move(*frame), std::nullopt};
    if (tracker) out.registration = tracker->Track(out.frame.timestamp, out.frame.depth, frame_inputs[n].prior_T_W_C, out.frame.color);
    ++n;
    return out;
  });
  Eigen::VectorXf probabilities;
  for (int n = 0; n < total; ++n) {
    auto wait_start = Clock::now();
    std::optional<Localized> localized = localize.Next();
    result.stage_wait_ms += MsSince(wait_start);
    if (!localized) throw Error("internal: pipeline stopped early");
    const RgbdImage* frame = &localized->frame;
    frame_inputs[n].registration = std::move(localized->registration);
    const size_t i = indices[n];
    FrameInputs& in = frame_inputs[n];
    if (config.method == MapMethod::kHysteresis) {
      probabilities = selection.normalized.row(static_cast<Eigen::Index>(i)).transpose();
      in.probabilities = &probabilities;
    } else {
      in.detections = &detections[i];
    }
    const FrameReport report = mapper->ProcessFrame(*frame, in);
    result.register_ms += report.register_ms;
    result.cloud_ms += report.cloud_ms;
    result.integrate_ms += report.integrate_ms;
    result.labels_ms += report.labels_ms;
    result.posts_ms += report.posts_ms;
    result.posts += report.posts;
    if (report.registration) {
      result.registration.push_back(*report.registration);
      result.frames_failed_registration += report.registration->fallback;
    }
    if (report.integrated) {
      ++result.frames_integrated;
      result.poses.push_back({frame->timestamp, report.T_W_C});
      if (config.method == MapMethod::kHysteresis) {
        result.profile.push_back({frame->timestamp, probabilities, mapper->cycle_open()});
      }
    } else {
      ++result.frames_skipped_failed;
    }
    if (progress) progress(n + 1, total);
  }
  CheckSomethingWasMapped(sequence, config, result, mapper->map());
  const auto finish_start = Clock::now();
  mapper->Finish();
  result.finish_ms = MsSince(finish_start);
  result.total_ms = MsSince(run_start);
  return result;
}

}  // namespace semap
