#include "semap/mapping/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <future>
#include <cstdio>
#include <optional>
#include <sstream>
#include <cmath>

#include "semap/base/error.hpp"
#include "semap/base/stopwatch.hpp"
#include "semap/mapping/mapping_settings.hpp"
#include "semap/base/async_stage.hpp"
#include "semap/base/buffer_pool.hpp"
#include "semap/registration/color_registration.hpp"
#include "semap/registration/depth_filter.hpp"
#include "semap/registration/loop_closure.hpp"

namespace semap {

namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

StageTimes& StageTimes::operator+=(const StageTimes& o) {
  wait_ms += o.wait_ms;
  register_ms += o.register_ms;
  network_ms += o.network_ms;
  cloud_ms += o.cloud_ms;
  integrate_ms += o.integrate_ms;
  labels_ms += o.labels_ms;
  finish_ms += o.finish_ms;
  return *this;
}

void Validate(const MapConfig& config) {
  FindLabelingMethod(config.method);
  MapConfig copy = config;  // the table binds to fields
  CheckSettings(Settings(copy));
  Validate(config.cloud);
  Validate(config.preselect);
  Validate(config.hysteresis);
  Validate(config.posts);
}

void Validate(const PoseConfig& poses) {
  if (poses.source != "icp") return;
  Validate(poses.registration);
  if (poses.initial_pose != "identity" && poses.initial_pose != "groundtruth") ParsePoseText(poses.initial_pose);
}

Eigen::Isometry3d ParsePoseText(const std::string& text) {
  const UsageError not_seven("--initial-pose", "must be identity, groundtruth or seven numbers "
                                               "\"tx ty tz qx qy qz qw\", not '" + text + "'");
  std::istringstream in(text);
  double v[7];
  int n = 0;
  for (std::string word; in >> word; ++n) {
    char* end = nullptr;
    const double value = std::strtod(word.c_str(), &end);
    if (n == 7 || *end != '\0' || !std::isfinite(value)) throw not_seven;
    v[n] = value;
  }
  if (n != 7) throw not_seven;
  Eigen::Isometry3d T_W_C;
  if (const std::string why = PoseFromValues(v, T_W_C); !why.empty()) throw UsageError("--initial-pose", why);
  return T_W_C;
}

Mapper::Mapper(const Intrinsics& intrinsics, const MapConfig& config, std::unique_ptr<LabelingMethod> method)
    : intrinsics_(intrinsics), cloud_config_(config.cloud),
      noise_merge_sigmas_(config.noise_merge_sigmas), threads_(config.threads),
      map_(config.voxel_m), method_(std::move(method)) {}

void Mapper::BackProjectFrame(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C, WorldCloud& cloud) const {
  // Depth to cloud, placed in the world (Escalona et al. Sec. III-A).
  BackProjectToWorld(frame.depth, frame.color, intrinsics_, cloud_config_, T_W_C.cast<float>(), cloud);
}

FrameReport Mapper::ProcessFrame(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C, const FrameLabels& labels) {
  Stopwatch watch;
  BackProjectFrame(frame, T_W_C, cloud_);
  const double cloud_ms = watch.Lap();
  FrameReport report = ProcessFrame(frame, T_W_C, cloud_, labels);
  report.time.cloud_ms = cloud_ms;
  return report;
}

FrameReport Mapper::ProcessFrame(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C, const WorldCloud& cloud,
                                 const FrameLabels& labels) {
  FrameReport report;
  report.points = cloud.points_W.size();
  Stopwatch watch;

  // Integrate into the voxel map; depth noise does not thicken surfaces seen before.
  SensorView view;
  view.origin_W = T_W_C.translation().cast<float>();
  view.axis_W = T_W_C.linear().col(2).cast<float>().normalized();
  view.merge_sigmas = static_cast<float>(noise_merge_sigmas_);
  map_.Insert(cloud.points_W, &touched_, &view, threads_);
  report.voxels = touched_.size();
  report.time.integrate_ms = watch.Lap();

  // Update the labels: hysteresis label clouds (Algorithm 1) or posts (Sec. IV-B).
  method_->AddFrame({frame, T_W_C, cloud, touched_}, labels, map_);
  report.time.labels_ms = watch.Lap();
  return report;
}

void Mapper::Finish() { method_->Finish(map_); }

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


/// The frames to map: their index in the sequence, the given pose (ground
/// truth or a file) or the ICP motion prior.
struct FramePlan {
  size_t index = 0;
  std::optional<Eigen::Isometry3d> T_W_C;        ///< given pose
  std::optional<Eigen::Isometry3d> prior_T_W_C;  ///< ICP motion prior (--init-poses)
};

/// A given trajectory interpolated at the frame times (frames outside it are
/// skipped and counted), or the frames as they are for ICP with an optional
/// prior trajectory.
std::vector<FramePlan> PlanFrames(const Sequence& sequence, const PoseConfig& poses, double max_dt_s,
                                  int& frames_without_pose) {
  const Trajectory given = GivenTrajectory(sequence, poses);
  const Trajectory prior = poses.init_poses.empty() ? Trajectory{} : ReadTumTrajectory(poses.init_poses);
  std::vector<FramePlan> plan;
  for (size_t i = 0; i < sequence.frames.size(); ++i) {
    const double t = sequence.frames[i].timestamp;
    FramePlan frame{i, std::nullopt, std::nullopt};
    if (!given.empty()) {
      frame.T_W_C = InterpolatePose(given, t, max_dt_s);
      if (!frame.T_W_C) {
        ++frames_without_pose;
        continue;
      }
    }
    if (!prior.empty()) frame.prior_T_W_C = InterpolatePose(prior, t, max_dt_s);
    plan.push_back(frame);
  }
  if (plan.empty()) {
    throw InputError(poses.source == "groundtruth" ? sequence.dir + "/groundtruth.txt" : poses.source,
                     "no frame time lies within the trajectory");
  }
  return plan;
}

/// The registration settings with the first camera's pose of --initial-pose.
RegistrationConfig WithInitialPose(const PoseConfig& poses, const Sequence& sequence,
                                   const std::vector<FramePlan>& plan, double max_dt_s) {
  RegistrationConfig config = poses.registration;
  if (poses.initial_pose == "identity") return config;
  if (poses.initial_pose != "groundtruth") {
    config.initial_T_W_C = ParsePoseText(poses.initial_pose);
    return config;
  }
  const std::string path = sequence.dir + "/groundtruth.txt";
  if (!sequence.groundtruth || sequence.groundtruth->empty()) {
    throw InputError(path, "missing or empty (needed by --initial-pose groundtruth)");
  }
  const double t = sequence.frames[plan.front().index].timestamp;
  config.initial_T_W_C = InterpolatePose(*sequence.groundtruth, t, max_dt_s);
  if (!config.initial_T_W_C) {
    throw InputError(path, "has no pose at the first frame's time (needed by --initial-pose groundtruth)");
  }
  return config;
}

/// --photometric auto decided on up to five frames spread over the sequence
/// (the colour check of color_registration.hpp); on and off stay.
RegistrationConfig WithPhotometric(RegistrationConfig config, const Sequence& sequence,
                                   const std::vector<FramePlan>& plan, MapResult& result) {
  if (config.photometric == PhotometricMode::kAuto) {
    std::vector<cv::Mat> depth_m, color;
    constexpr size_t kFrames = 5;
    for (size_t i = 0; i < kFrames && i < plan.size(); ++i) {
      const RgbdImage image = LoadRgbd(sequence.frames[plan[i * plan.size() / kFrames].index], sequence.intrinsics);
      depth_m.push_back(DepthToMetres(image.depth, sequence.intrinsics.depth_scale, config.min_depth_m,
                                      config.max_depth_m));
      color.push_back(image.color);
    }
    const ColorRegistrationCheck check = CheckColorRegistration(depth_m, color);
    config.photometric = check.registered ? PhotometricMode::kOn : PhotometricMode::kOff;
    result.photometric_reason = check.reason;
  }
  result.photometric = config.photometric == PhotometricMode::kOn && config.photometric_scale_m > 0 ? "on" : "off";
  return config;
}

/// A decoded frame, with the boxes of an inline detector.
struct DecodedFrame {
  RgbdImage image;
  std::vector<BoxDetection> boxes;
  double network_ms = 0;
};

/// A decoded frame with its resolved pose.
struct PosedFrame {
  size_t index = 0;
  DecodedFrame decoded;
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  std::optional<FrameRegistration> registration;  ///< when registered with ICP
  bool integrate = true;  ///< false: registration failed and failed frames are skipped
  WorldCloud cloud;       ///< back-projected at T_W_C when the poses are given
  double cloud_ms = 0;
};

/// The second pass of loop closure: the integrated frames decoded again and
/// integrated at their optimized poses (rows of result.registration) into
/// `mapper`, emptied first (so one map is in memory at a time, not two);
/// result.poses holds those poses afterwards.
void Reintegrate(const Sequence& sequence, const std::vector<FramePlan>& plan, const std::vector<bool>& integrated,
                 const std::vector<std::vector<BoxDetection>>& boxes_of, const SequenceLabels& labels,
                 MapResult& result, const MapInputs& inputs, const MapConfig& config,
                 const std::function<void(int, int)>& progress, Mapper& mapper) {
  const LabelingMethodInfo& method = FindLabelingMethod(config.method);
  mapper = Mapper(sequence.intrinsics, config, method.make({sequence.intrinsics, config, labels}));
  const int total = static_cast<int>(plan.size());
  AsyncStage<RgbdImage> decode([&, n = 0]() mutable -> std::optional<RgbdImage> {
    while (n < total && !integrated[n]) ++n;
    if (n == total) return std::nullopt;
    return LoadRgbd(sequence.frames[plan[n++].index], sequence.intrinsics);
  });
  result.poses.clear();
  for (int n = 0; n < total; ++n) {
    if (!integrated[n]) continue;
    std::optional<RgbdImage> image = decode.Next();
    if (!image) throw Error("internal: second pass stopped early");
    const Eigen::Isometry3d& T_W_C = result.registration[n].T_W_C;
    const FrameLabels frame_labels = inputs.detect ? FrameLabels{{}, &boxes_of[n]} : labels.Of(plan[n].index);
    mapper.ProcessFrame(*image, T_W_C, frame_labels);
    result.poses.push_back({image->timestamp, T_W_C});
    if (progress) progress(n + 1, total);
  }
}

}  // namespace

MapRun MapSequence(const Sequence& sequence, const MapInputs& inputs, const PoseConfig& poses,
                   const MapConfig& config, const std::function<void(int, int)>& progress,
                   const std::function<void(const VoxelMap&)>& alongside_finish) {
  Validate(config);
  Validate(poses);
  const LabelingMethodInfo& method = FindLabelingMethod(config.method);
  const auto run_start = Clock::now();
  MapResult result;
  result.intrinsics = sequence.intrinsics;
  result.intrinsics_source = sequence.intrinsics_source;
  result.frames_total = static_cast<int>(sequence.frames.size());
  result.unmatched_color = sequence.unmatched_color;

  // The network outputs matched to the frames, and the frames to map.
  const SequenceLabels labels =
      ReadSequenceLabels(method.source, inputs, sequence, config.preselect, config.max_dt_s);
  const std::vector<FramePlan> plan = PlanFrames(sequence, poses, config.max_dt_s, result.frames_without_pose);
  Mapper mapper(sequence.intrinsics, config, method.make({sequence.intrinsics, config, labels}));

  // Decoding, an inline detector and ICP registration run ahead in their own
  // stages (threads), overlapping the integration of earlier frames; each
  // stage keeps frame order, so results do not depend on the threads.
  const int total = static_cast<int>(plan.size());
  AsyncStage<RgbdImage> decode([&, n = 0]() mutable -> std::optional<RgbdImage> {
    if (n == total) return std::nullopt;
    return LoadRgbd(sequence.frames[plan[n++].index], sequence.intrinsics);
  });
  AsyncStage<DecodedFrame> detect([&]() -> std::optional<DecodedFrame> {
    std::optional<RgbdImage> image = decode.Next();
    if (!image) return std::nullopt;
    DecodedFrame frame{std::move(*image), {}, 0.0};
    if (inputs.detect) {
      const auto start = Clock::now();
      // Rounded as detections.csv holds them: a run from that file gives this map.
      for (const BoxDetection& box : inputs.detect(frame.image.color)) frame.boxes.push_back(RoundedAsInCsv(box));
      frame.network_ms = MsSince(start);
    }
    return frame;
  });
  std::optional<Tracker> tracker;
  if (poses.source == "icp") {
    tracker.emplace(sequence.intrinsics,
                    WithPhotometric(WithInitialPose(poses, sequence, plan, config.max_dt_s), sequence, plan, result));
  }
  // At most queue + 2 clouds are in flight (about 10 MB each at 640x480).
  constexpr size_t kLocalizeQueue = 2;
  BufferPool<WorldCloud> clouds(kLocalizeQueue + 2);
  AsyncStage<PosedFrame> localize([&, n = 0]() mutable -> std::optional<PosedFrame> {
    std::optional<DecodedFrame> decoded = detect.Next();
    if (!decoded) return std::nullopt;
    const FramePlan& planned = plan[n++];
    PosedFrame frame;
    frame.index = planned.index;
    frame.decoded = std::move(*decoded);
    const RgbdImage& image = frame.decoded.image;
    if (tracker) {
      frame.registration = tracker->Track(image.timestamp, image.depth, planned.prior_T_W_C, image.color);
      frame.T_W_C = frame.registration->T_W_C;
      // A failed registration keeps the motion prior; by default such a
      // frame is not integrated, so that it cannot smear the labels.
      frame.integrate = !frame.registration->fallback || poses.integrate_failed;
    } else {
      frame.T_W_C = *planned.T_W_C;
    }
    // With given poses this stage has nothing else to do: the frame is
    // back-projected here, off the integrating thread, into a buffer the
    // integration handed back (no 10 MB allocation per frame). ICP keeps
    // this stage busy already (it would become the slower one).
    if (!tracker) {
      frame.cloud = clouds.Take();
      const auto start = Clock::now();
      mapper.BackProjectFrame(image, frame.T_W_C, frame.cloud);
      frame.cloud_ms = MsSince(start);
    }
    return frame;
  }, kLocalizeQueue);

  result.detected_inline = static_cast<bool>(inputs.detect);
  std::vector<bool> integrated(plan.size(), false);                 // for a second pass
  std::vector<std::vector<BoxDetection>> boxes_of(plan.size());     // ... with an inline detector
  for (int n = 0; n < total; ++n) {
    const auto wait_start = Clock::now();
    std::optional<PosedFrame> frame = localize.Next();
    result.time.wait_ms += MsSince(wait_start);
    if (!frame) throw Error("internal: pipeline stopped early");
    const RgbdImage& image = frame->decoded.image;
    if (frame->registration) {
      result.registration.push_back(*frame->registration);
      result.frames_failed_registration += frame->registration->fallback;
      result.time.register_ms += frame->registration->elapsed_ms;
    }
    if (inputs.detect) {
      result.time.network_ms += frame->decoded.network_ms;
      for (const BoxDetection& box : frame->decoded.boxes) result.detections.push_back({image.timestamp, 0, box});
    }
    if (frame->integrate) {
      const FrameLabels frame_labels =
          inputs.detect ? FrameLabels{{}, &frame->decoded.boxes} : labels.Of(frame->index);
      if (tracker) {
        result.time += mapper.ProcessFrame(image, frame->T_W_C, frame_labels).time;
      } else {
        result.time += mapper.ProcessFrame(image, frame->T_W_C, frame->cloud, frame_labels).time;
        result.time.cloud_ms += frame->cloud_ms;
        clouds.Give(std::move(frame->cloud));
      }
      ++result.frames_integrated;
      result.poses.push_back({image.timestamp, frame->T_W_C});
      integrated[n] = true;
    } else {
      ++result.frames_skipped_failed;
    }
    if (inputs.detect) boxes_of[n] = std::move(frame->decoded.boxes);
    if (progress) progress(n + 1, total);
  }
  CheckSomethingWasMapped(sequence, config, result, mapper.map());
  // Loop closure: the pose graph over the whole run; when it moved the
  // poses, the map is built again from them.
  if (tracker && poses.registration.loop.enabled) {
    result.loop_closure = CloseLoops(result.registration, tracker->loops(), poses.registration.loop);
    if (result.loop_closure.optimized) {
      const auto start = Clock::now();
      Reintegrate(sequence, plan, integrated, boxes_of, labels, result, inputs, config, progress, mapper);
      result.reintegrated = true;
      result.reintegrate_ms = MsSince(start);
    }
  }
  std::future<void> alongside;
  if (alongside_finish && config.threads > 1) {
    alongside = std::async(std::launch::async, alongside_finish, std::cref(mapper.map()));
  }
  const auto finish_start = Clock::now();
  mapper.Finish();
  result.time.finish_ms = MsSince(finish_start);
  if (alongside.valid()) {
    alongside.get();
  } else if (alongside_finish) {
    alongside_finish(mapper.map());
  }
  result.total_ms = MsSince(run_start);
  return {std::move(mapper), std::move(result)};
}

}  // namespace semap
