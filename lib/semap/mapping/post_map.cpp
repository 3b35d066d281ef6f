#include "semap/mapping/post_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "semap/base/error.hpp"
#include "semap/mapping/mapping_settings.hpp"
#include "semap/mapping/beam.hpp"

namespace semap {
namespace {

/// Frame depth at pixel (u, v) rounded to the nearest pixel [m]; 0 when there
/// is no reading in [min_depth_m, max_depth_m] or the pixel is outside.
double DepthAt(const cv::Mat& depth, const Intrinsics& k, double u, double v, double min_m, double max_m) {
  if (depth.empty() || depth.type() != CV_16UC1) return 0.0;
  const long ui = std::lround(u), vi = std::lround(v);
  if (ui < 0 || vi < 0 || ui >= depth.cols || vi >= depth.rows) return 0.0;
  const double z = depth.at<uint16_t>(static_cast<int>(vi), static_cast<int>(ui)) / k.depth_scale;
  return (z >= min_m && z <= max_m) ? z : 0.0;
}

}  // namespace

PostsReport& PostsReport::operator+=(const PostsReport& o) {
  boxes += o.boxes;
  beams_cast += o.beams_cast;
  map_hits += o.map_hits;
  depth_fallbacks += o.depth_fallbacks;
  no_post += o.no_post;
  behind_object += o.behind_object;
  posts_placed += o.posts_placed;
  merged += o.merged;
  weakened += o.weakened;
  decay_visited += o.decay_visited;
  removed += o.removed;
  return *this;
}

void Validate(const PostsConfig& c) {
  PostsConfig copy = c;  // the table binds to fields
  CheckSettings(Settings(copy));
  // A post counts at most 255 unsupported views: by then it must be removed
  // or its strength negligible.
  if (c.decay > 0.0 && !(std::pow(1.0 - c.decay, 255) < std::max(c.remove_below, 1e-3))) {
    throw UsageError("--post-decay", "must be 0 (off) or large enough that (1 - decay)^255 is below "
                                     "max(--post-remove-below, 0.001): posts count at most 255 unsupported views");
  }
  if (!(c.depth_tolerance_m > 0.0)) throw UsageError("--depth-tolerance", "must be > 0");
  if (!(c.min_depth_m >= 0.0 && c.min_depth_m < c.max_depth_m)) {
    throw UsageError("--min-depth", "must be >= 0 and below --max-depth");
  }
  Validate(c.influence);
}

namespace {

constexpr uint32_t kMaxFrames = 0xFFFFFFu;

double CheckedVoxel(double voxel_m) {
  if (!(voxel_m > 0.0) || !std::isfinite(voxel_m)) throw UsageError("--voxel", "must be > 0");
  return voxel_m;
}

/// False when no point of the box [lo_W, hi_W] can be observed by the camera
/// (in front between min_z_m and max_z_m, projecting inside the image): all
/// eight corners lie outside one of the frustum's six planes. Conservative.
bool BoxMayBeInView(const Eigen::Vector3f& lo_W, const Eigen::Vector3f& hi_W, const Eigen::Isometry3f& T_C_W,
                    const Intrinsics& k, double min_z_m, double max_z_m) {
  // Planes a . p_C + b >= 0, with half a pixel and a millimetre to spare.
  const float fx = static_cast<float>(k.fx), fy = static_cast<float>(k.fy);
  const float left = static_cast<float>(k.cx + 1.0), right = static_cast<float>(k.width - k.cx);
  const float top = static_cast<float>(k.cy + 1.0), bottom = static_cast<float>(k.height - k.cy);
  const Eigen::Vector3f planes[6] = {{0, 0, 1}, {0, 0, -1}, {fx, 0, left}, {-fx, 0, right}, {0, fy, top}, {0, -fy, bottom}};
  const float offsets[6] = {-static_cast<float>(min_z_m) + 1e-3f, static_cast<float>(max_z_m) + 1e-3f, 0, 0, 0, 0};
  Eigen::Vector3f corners_C[8];
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3f corner_W(c & 1 ? hi_W.x() : lo_W.x(), c & 2 ? hi_W.y() : lo_W.y(), c & 4 ? hi_W.z() : lo_W.z());
    corners_C[c] = T_C_W * corner_W;
  }
  for (int i = 0; i < 6; ++i) {
    bool all_outside = true;
    for (int c = 0; c < 8 && all_outside; ++c) all_outside = planes[i].dot(corners_C[c]) + offsets[i] < 0.0f;
    if (all_outside) return false;
  }
  return true;
}

}  // namespace

PostMap::PostMap(const PostsConfig& config, double voxel_m, std::vector<std::string> labels)
    : config_((Validate(config), config)),
      store_(config.post_merge_m > 0.0 ? config.post_merge_m : CheckedVoxel(voxel_m)) {
  const double keep = 1.0 - config_.decay;
  for (int m = 0; m < 256; ++m) strength_of_misses_[m] = static_cast<float>(std::pow(keep, m));
  for (const std::string& name : labels) LabelIndex(name);
}

uint16_t PostMap::LabelIndex(const std::string& name) {
  const auto it = label_index_.find(name);
  if (it != label_index_.end()) return it->second;
  if (labels_.size() >= 65535) throw Error("posts: more than 65535 labels");
  const uint16_t index = static_cast<uint16_t>(labels_.size());
  labels_.push_back(name);
  label_index_.emplace(name, index);
  return index;
}

bool PostMap::AddPost(const Eigen::Vector3f& position_W, uint16_t label, float score, uint32_t frame,
                      const PostAlternatives& alternatives) {
  if (frame > kMaxFrames) throw Error("posts: more than 16.7 M frames");
  PostStore::MergePlan plan;
  store_.Plan(PackPostPosition(position_W), label, &plan);
  return AddPlanned(plan, score, frame, alternatives);
}

size_t PostMap::AddPosts(const std::vector<NewPost>& posts) {
  // Post i + kAhead is planned (its merge-table slots prefetched) once post
  // i is added: far enough for the slots to arrive, near enough that the
  // plans stay in L1.
  constexpr size_t kAhead = 8;
  static const PostAlternatives kNone;
  PostStore::MergePlan plans[kAhead];
  const auto plan = [&](size_t i) {
    if (posts[i].frame > kMaxFrames) throw Error("posts: more than 16.7 M frames");
    store_.Plan(PackPostPosition(posts[i].position_W), posts[i].label, &plans[i % kAhead]);
  };
  for (size_t i = 0; i < std::min(posts.size(), kAhead); ++i) plan(i);
  size_t merged = 0;
  for (size_t i = 0; i < posts.size(); ++i) {
    const NewPost& post = posts[i];
    merged += AddPlanned(plans[i % kAhead], post.score, post.frame, post.alternatives ? *post.alternatives : kNone);
    if (i + kAhead < posts.size()) plan(i + kAhead);
  }
  return merged;
}

bool PostMap::AddPlanned(const PostStore::MergePlan& plan, float score, uint32_t frame,
                         const PostAlternatives& alternatives) {
  const uint64_t q = plan.position_q;
  PostStore::MergeSearch search;
  if (!store_.FindMergeTarget(plan, &search)) {
    Post post;
    post.position_q = q;
    post.score_max = post.score_sum = score;
    post.frame_misses = frame;
    post.label = plan.label;
    const PostId id = store_.Add(post, search);
    if (!alternatives.empty()) store_.SetAlternatives(id, alternatives);
    return false;
  }
  PostId id = search.target;
  Post* post = &store_.at(id);
  if (post->count < 65535) {
    post->score_sum += score;
    const uint64_t mean_q = MergedPosition(post->position_q, post->count++, q);
    id = store_.Move(id, mean_q);
    post = &store_.at(id);
  }
  if (score > post->score_max) {
    post->score_max = score;
    store_.SetAlternatives(id, alternatives);
  }
  post->frame_misses = frame;  // supported: misses = 0
  return true;
}

void PostMap::Decay(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C, const Intrinsics& k,
                    const std::vector<BoxDetection>& detections, PostsReport& report) {
  // Sec. IV: a post this frame looks at (inside the image, and the depth
  // there agrees with the post's depth) whose label no detection box covering
  // it supports loses strength; below remove_below it is removed. Only the
  // regions whose box meets the view are visited.
  if (config_.decay <= 0.0 || store_.size() == 0) return;
  const Eigen::Isometry3f T_C_W = T_W_C.inverse().cast<float>();
  std::vector<int> box_labels;  // label index of each detection, -1 = no post has it
  for (const BoxDetection& d : detections) {
    const auto it = label_index_.find(d.label);
    box_labels.push_back(it == label_index_.end() ? -1 : it->second);
  }
  const double max_z = config_.max_depth_m + config_.depth_tolerance_m;
  for (uint32_t r = 0; r < store_.regions(); ++r) {
    if (store_.RegionSize(r) == 0) continue;
    Eigen::Vector3f lo_W, hi_W;
    store_.RegionBounds(r, &lo_W, &hi_W);
    if (!BoxMayBeInView(lo_W, hi_W, T_C_W, k, config_.min_depth_m, max_z)) continue;
    report.decay_visited += store_.RegionSize(r);
    for (uint32_t n = store_.RegionSize(r); n-- > 0;) {  // removal moves the last post to n
      Post& post = store_.at({r, n});
      const Eigen::Vector3f p_C = T_C_W * post.position_W();
      if (p_C.z() < config_.min_depth_m) continue;
      const double u = k.fx * p_C.x() / p_C.z() + k.cx, v = k.fy * p_C.y() / p_C.z() + k.cy;
      if (u < -0.5 || v < -0.5 || u >= k.width - 0.5 || v >= k.height - 0.5) continue;
      const double z = DepthAt(frame.depth, k, u, v, config_.min_depth_m, config_.max_depth_m);
      if (z <= 0.0 || std::abs(z - p_C.z()) > config_.depth_tolerance_m) continue;
      bool supported = false;
      for (size_t i = 0; i < detections.size() && !supported; ++i) {
        const BoxDetection& d = detections[i];
        supported = box_labels[i] == post.label && u >= d.x_min && u <= d.x_max && v >= d.y_min && v <= d.y_max;
      }
      if (supported) continue;
      ++report.weakened;
      if (post.misses() < 255) post.frame_misses += uint32_t{1} << 24;
      if (Strength(post) < config_.remove_below) {
        store_.Remove({r, n});
        ++report.removed;
      }
    }
  }
}

PostsReport PostMap::AddFrame(const VoxelMap& map_W, const RgbdImage& frame, const Eigen::Isometry3d& T_W_C,
                              const Intrinsics& k, const std::vector<BoxDetection>& detections) {
  PostsReport report;
  if (frame_timestamps_.size() > kMaxFrames) throw Error("posts: more than 16.7 M frames");
  const uint32_t frame_index = static_cast<uint32_t>(frame_timestamps_.size());
  frame_timestamps_.push_back(frame.timestamp);
  // 1. Noise resistance: weaken posts this frame sees without support.
  Decay(frame, T_W_C, k, detections, report);
  // 2. Beam casting (Sec. IV-B): each beam's first occupied voxel, else the
  //    frame's depth at the pixel, becomes a post; 3. merge (Sec. IV-E).
  //    The frame's posts are added together, in the order of the beams.
  const Eigen::Vector3d origin_W = T_W_C.translation();
  const Eigen::Isometry3d T_C_W = T_W_C.inverse();
  std::vector<PostAlternatives> alternatives_of_box(detections.size());  // NewPost points into it
  std::vector<NewPost> new_posts;
  for (size_t b = 0; b < detections.size(); ++b) {
    const BoxDetection& d = detections[b];
    ++report.boxes;
    const uint16_t label = LabelIndex(d.label);
    PostAlternatives& alternatives = alternatives_of_box[b];
    for (const ScoredLabel& alt : d.alternatives) alternatives.emplace_back(LabelIndex(alt.label), alt.score);
    // The box's beam ends (first hit, else the frame's depth) and their depth in the camera [m].
    std::vector<std::pair<Eigen::Vector3f, double>> ends;
    ends.reserve(static_cast<size_t>(config_.beams) * config_.beams);
    for (const Eigen::Vector2d& uv : BeamPixels(d, config_.beams, config_.box_shrink)) {
      ++report.beams_cast;
      const Eigen::Vector3d ray_C((uv.x() - k.cx) / k.fx, (uv.y() - k.cy) / k.fy, 1.0);
      const int64_t hit = CastBeam(map_W, origin_W, T_W_C.linear() * ray_C, config_.max_range_m);
      Eigen::Vector3f p_W;
      if (hit >= 0) {
        ++report.map_hits;
        p_W = map_W.Position(static_cast<uint32_t>(hit));
      } else {
        const double z = DepthAt(frame.depth, k, uv.x(), uv.y(), config_.min_depth_m, config_.max_depth_m);
        if (z <= 0.0) {
          ++report.no_post;
          continue;
        }
        ++report.depth_fallbacks;
        const double u = std::lround(uv.x()), v = std::lround(uv.y());
        p_W = (T_W_C * Eigen::Vector3d((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z)).cast<float>();
      }
      ends.emplace_back(p_W, (T_C_W * p_W.cast<double>()).z());
    }
    // Ends far behind the box's median end are background seen past the
    // object (between a chair's legs, beside a trash can): no post.
    double max_depth = std::numeric_limits<double>::infinity();
    if (config_.box_depth_gate_m > 0 && !ends.empty()) {
      std::vector<double> depths;
      depths.reserve(ends.size());
      for (const auto& e : ends) depths.push_back(e.second);
      const auto median = depths.begin() + depths.size() / 2;
      std::nth_element(depths.begin(), median, depths.end());
      max_depth = *median + config_.box_depth_gate_m;
    }
    footprints_.BeginBox(label, frame_index);
    for (const auto& [p_W, depth] : ends) {
      if (depth > max_depth) {
        ++report.behind_object;
        continue;
      }
      footprints_.AddEnd(p_W);
      new_posts.push_back({p_W, label, d.score, frame_index, &alternatives});
    }
  }
  report.merged = static_cast<int64_t>(AddPosts(new_posts));
  report.posts_placed = static_cast<int64_t>(new_posts.size()) - report.merged;
  total_ += report;
  return report;
}

size_t PostMap::MemoryBytes() const {
  return store_.MemoryBytes() + frame_timestamps_.capacity() * sizeof(double) + footprints_.MemoryBytes();
}

InfluencePosts ToInfluencePosts(const PostMap& posts) {
  InfluencePosts out;
  out.positions_W.reserve(posts.size());
  out.labels.reserve(posts.size());
  out.weights.reserve(posts.size());
  posts.ForEachPost([&](const Post& p, const PostAlternatives&) {
    out.positions_W.push_back(p.position_W());
    out.labels.push_back(p.label);
    out.weights.push_back(p.score_mean() * posts.Strength(p));
  });
  return out;
}

}  // namespace semap
