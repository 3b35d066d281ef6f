#include "semap/posts_pipeline.hpp"

#include <nlohmann/json.hpp>
#include <pcl/common/transforms.h>

#include <chrono>

#include "semap/error.hpp"
#include "semap/export.hpp"
#include "semap/labels.hpp"
#include "semap/map_output.hpp"
#include "semap/prefetch.hpp"

namespace semap {

namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

nlohmann::json ToJson(const PostsReport& r) {
  return {{"boxes", r.boxes},           {"beams_cast", r.beams_cast},     {"map_hits", r.map_hits},
          {"depth_fallbacks", r.depth_fallbacks}, {"no_post", r.no_post}, {"posts_placed", r.posts_placed},
          {"merged", r.merged},         {"weakened", r.weakened},         {"removed", r.removed}};
}

}  // namespace

PostsMapper::PostsMapper(const Intrinsics& intrinsics, const MapConfig& map_config, const PostsConfig& posts_config)
    : intrinsics_(intrinsics),
      map_config_(map_config),
      map_(map_config.voxel_m),
      posts_(posts_config, map_config.voxel_m) {}

PostsFrameReport PostsMapper::ProcessFrame(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C,
                                           const std::vector<BoxDetection>& detections) {
  PostsFrameReport report;
  report.timestamp = frame.timestamp;

  // Depth to cloud in the camera frame.
  auto start = Clock::now();
  BackProject(frame.depth, frame.color, intrinsics_, map_config_.cloud, points_C_);
  report.points = points_C_.size();
  report.cloud_ms = MsSince(start);

  // Register into the world frame and integrate into the voxel map.
  start = Clock::now();
  pcl::transformPointCloud(points_C_, points_W_, T_W_C.cast<float>().matrix());
  map_.Insert(points_W_, &touched_);
  report.voxels = touched_.size();
  report.integrate_ms = MsSince(start);

  // Posts: decay, beam casting and merging (Sec. IV-B/E/F).
  start = Clock::now();
  report.posts = posts_.AddFrame(map_, frame, T_W_C, intrinsics_, detections);
  report.posts_ms = MsSince(start);
  return report;
}

PostsMapResult MapSequencePosts(const Sequence& sequence, const std::string& detections_path,
                                const PoseOptions& poses, const MapConfig& map_config,
                                const PostsConfig& posts_config, std::unique_ptr<PostsMapper>& mapper,
                                const std::function<void(int, int)>& progress) {
  Validate(map_config);
  Validate(posts_config);
  const auto run_start = Clock::now();
  PostsMapResult result;
  result.frames_total = static_cast<int>(sequence.frames.size());
  result.unmatched_color = sequence.unmatched_color;

  // Detections, grouped per frame by nearest timestamp.
  std::vector<double> frame_times;
  for (const auto& f : sequence.frames) frame_times.push_back(f.timestamp);
  const std::vector<DetectionRow> rows = ReadDetections(detections_path, sequence.intrinsics);
  result.detections_read = static_cast<int>(rows.size());
  const auto detections = GroupDetectionsByFrame(rows, frame_times, map_config.max_dt_s, &result.detections_unmatched);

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
    const auto pose = InterpolatePose(trajectory, sequence.frames[i].timestamp, map_config.max_dt_s);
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
  mapper = std::make_unique<PostsMapper>(sequence.intrinsics, map_config, posts_config);
  FramePrefetcher prefetch(sequence.frames, indices, sequence.intrinsics);
  const int total = static_cast<int>(indices.size());
  for (int n = 0; n < total; ++n) {
    auto wait_start = Clock::now();
    std::optional<RgbdImage> frame = prefetch.Next();
    result.decode_wait_ms += MsSince(wait_start);
    if (!frame) throw Error("internal: decoder stopped early");
    const PostsFrameReport report = mapper->ProcessFrame(*frame, T_W_C[n], detections[indices[n]]);
    result.cloud_ms += report.cloud_ms;
    result.integrate_ms += report.integrate_ms;
    result.posts_ms += report.posts_ms;
    result.posts += report.posts;
    result.poses.push_back({frame->timestamp, T_W_C[n]});
    ++result.frames_integrated;
    if (progress) progress(n + 1, total);
  }

  // Label every map voxel by post influence (Sec. IV-C), one full pass.
  const auto label_start = Clock::now();
  std::vector<Eigen::Vector3f> points_W(mapper->map().size());
  for (size_t i = 0; i < points_W.size(); ++i) points_W[i] = mapper->map().Position(static_cast<uint32_t>(i));
  result.labeling = LabelPoints(points_W, mapper->posts(), posts_config.influence);
  result.label_ms = MsSince(label_start);
  result.total_ms = MsSince(run_start);
  return result;
}

void WritePostsMapOutputs(const OutputDir& out, const PostsMapResult& result, const PostsMapper& mapper,
                          const MapConfig& map_config, const PostsConfig& posts_config,
                          const std::string& config_text) {
  const auto start = Clock::now();
  const VoxelMap& map = mapper.map();
  const PostMap& posts = mapper.posts();
  const std::vector<std::string>& names = posts.labels();
  std::vector<ColorCloud> clouds(names.size());
  pcl::PointCloud<pcl::PointXYZRGBL> merged;
  for (size_t i = 0; i < map.size(); ++i) {
    const int32_t l = result.labeling.labels[i];
    if (l < 0) continue;
    const pcl::PointXYZRGB p = map.Point(static_cast<uint32_t>(i));
    clouds[l].push_back(p);
    const auto color = PaletteColor(l);
    pcl::PointXYZRGBL q;
    q.x = p.x, q.y = p.y, q.z = p.z;
    q.r = color[0], q.g = color[1], q.b = color[2], q.a = 255;
    q.label = static_cast<uint32_t>(l);
    merged.push_back(q);
  }
  nlohmann::json labels_json = nlohmann::json::array();
  std::string classes;
  std::vector<int> posts_per_label(names.size(), 0);
  for (const Post& p : posts.posts()) ++posts_per_label[p.label];
  for (size_t l = 0; l < names.size(); ++l) {
    SavePcd(out.Path("labels/" + FileNameOf(names[l]) + ".pcd"), clouds[l]);
    SavePly(out.Path("labels/" + FileNameOf(names[l]) + ".ply"), clouds[l]);
    classes += names[l] + "\n";
    labels_json.push_back({{"label", names[l]},
                           {"file", "labels/" + FileNameOf(names[l]) + ".pcd"},
                           {"points", clouds[l].size()},
                           {"posts", posts_per_label[l]}});
  }
  SavePcd(out.Path("map.pcd"), merged);
  SavePly(out.Path("map.ply"), merged);
  SavePcd(out.Path("cloud.pcd"), map.ToCloud());
  WriteTextAtomic(out.Path("classes.txt"), classes);
  WriteTumTrajectory(out.Path("poses.txt"), result.poses);
  WritePostsPcd(out.Path("posts.pcd"), posts);
  WritePostsCsv(out.Path("posts.csv"), posts);

  const double write_ms = MsSince(start);
  const InfluenceConfig& inf = posts_config.influence;
  nlohmann::json summary;
  summary["semap_version"] = SEMAP_VERSION;
  summary["method"] = "posts";
  summary["labels"] = labels_json;
  summary["map"] = {{"voxels", map.size()},
                    {"voxel_m", map.voxel_m()},
                    {"merged_points", merged.size()},
                    {"points_labeled", result.labeling.labeled},
                    {"points_unlabeled", map.size() - result.labeling.labeled}};
  summary["posts"] = ToJson(result.posts);
  summary["posts"]["stored"] = posts.size();
  summary["posts"]["bytes_per_post"] = posts.MemoryBytesPerPost();
  summary["frames"] = {{"associated", result.frames_total},
                       {"integrated", result.frames_integrated},
                       {"skipped_without_pose", result.frames_without_pose},
                       {"color_without_depth", result.unmatched_color}};
  summary["detections"] = {{"read", result.detections_read}, {"unmatched", result.detections_unmatched}};
  summary["time_ms"] = {{"decode_wait", result.decode_wait_ms}, {"cloud", result.cloud_ms},
                        {"integrate", result.integrate_ms},   {"posts", result.posts_ms},
                        {"label", result.label_ms},           {"mapping_total", result.total_ms},
                        {"write_outputs", write_ms}};
  summary["frames_per_s"] = result.total_ms > 0 ? 1000.0 * result.frames_integrated / result.total_ms : 0.0;
  summary["config"] = {{"voxel_m", map_config.voxel_m},
                       {"max_dt_s", map_config.max_dt_s},
                       {"min_depth_m", map_config.cloud.min_depth_m},
                       {"max_depth_m", map_config.cloud.max_depth_m},
                       {"stride", map_config.cloud.stride},
                       {"beams", posts_config.beams},
                       {"box_shrink", posts_config.box_shrink},
                       {"max_range_m", posts_config.max_range_m},
                       {"post_merge_m", posts_config.post_merge_m},
                       {"post_decay", posts_config.decay},
                       {"radius_m", inf.radius_m},
                       {"influence", ToString(inf.kind)},
                       {"epsilon_per_m2", inf.epsilon_per_m2},
                       {"score_weight", inf.score_weight},
                       {"min_influence", inf.min_influence},
                       {"config_ini", config_text}};
  WriteTextAtomic(out.Path("summary.json"), summary.dump(2) + "\n");
}

}  // namespace semap
