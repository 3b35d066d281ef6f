#include "semap/mapping/posts_method.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "semap/mapping/pipeline.hpp"

namespace semap {

PostsMethod::PostsMethod(const Intrinsics& intrinsics, const PostsConfig& config, double voxel_m,
                         int unmatched_rows)
    : intrinsics_(intrinsics), config_(config), posts_(config, voxel_m), unmatched_rows_(unmatched_rows) {}

void PostsMethod::AddFrame(const IntegratedFrame& frame, const FrameLabels& labels, const VoxelMap& map) {
  CountDetections(labels.boxes);
  if (!labels.boxes) return;
  total_ += posts_.AddFrame(map, frame.image, frame.T_W_C, intrinsics_, *labels.boxes);
}

uint32_t MinVoxelSamples(double samples_at_vga, const Intrinsics& intrinsics) {
  if (!(samples_at_vga > 0)) return 0;
  // Linear in the image's side: a surface voxel's samples grow with the
  // pixel count, a noise voxel keeps about one, so the threshold must stay
  // above one at lower resolutions (measured: bench_voxel_samples.sh).
  const double side = std::sqrt(static_cast<double>(intrinsics.width) * intrinsics.height / (640.0 * 480.0));
  return static_cast<uint32_t>(std::max(1.0, std::round(std::min(samples_at_vga, 1000.0) * side)));
}

void PostsMethod::Finish(const VoxelMap& map) {
  // Every map point takes the label of strongest post influence (Sec. IV-C),
  // but for the voxels of too few depth samples: far depth noise.
  const uint32_t min_samples = MinVoxelSamples(config_.min_voxel_samples, intrinsics_);
  size_t few_samples = 0;
  const Labeling labeling = LabelVoxels(map, min_samples, ToInfluencePosts(posts_), config_.influence, &few_samples);
  names_ = posts_.labels();
  clouds_ = LabelClouds(static_cast<int>(names_.size()));
  std::vector<std::vector<uint32_t>> members(names_.size());
  for (uint32_t v = 0; v < labeling.labels.size(); ++v) {
    if (labeling.labels[v] >= 0) members[labeling.labels[v]].push_back(v);
  }
  for (size_t l = 0; l < members.size(); ++l) clouds_.Add(static_cast<int>(l), members[l], map);
  points_labeled_ = labeling.labeled;
  points_unlabeled_ = map.size() - labeling.labeled;
  points_few_samples_ = few_samples;
}

std::vector<SupportPoint> PostsMethod::Support() const {
  std::vector<SupportPoint> support;
  support.reserve(posts_.size());
  uint32_t row = 0;  // the post's row in posts.csv, written in the same order
  posts_.ForEachPost([&](const Post& p, const PostAlternatives&) {
    support.push_back({p.position_W(), p.label, p.score_mean(), row++, p.frame()});
  });
  return support;
}

void PostsMethod::CountDetections(const std::vector<BoxDetection>* boxes) {
  ++frames_;
  for (auto& counts : detections_per_frame_) counts.resize(frames_, 0);
  if (!boxes) return;
  for (const BoxDetection& box : *boxes) {
    auto it = std::find(detected_labels_.begin(), detected_labels_.end(), box.label);
    if (it == detected_labels_.end()) {
      it = detected_labels_.insert(detected_labels_.end(), box.label);
      detections_per_frame_.emplace_back(frames_, 0);
    }
    ++detections_per_frame_[it - detected_labels_.begin()][frames_ - 1];
  }
}

ProfileData PostsMethod::Profile() const {
  ProfileData data;
  data.title = "Detections per label and frame (posts)";
  data.value_name = "detections";
  for (size_t f = 0; f < frames_; ++f) data.frames_x.push_back(static_cast<double>(f));
  // Map labels keep their map.ply colour; labels without a post follow them.
  int next_color = static_cast<int>(names_.size());
  for (size_t k = 0; k < detected_labels_.size(); ++k) {
    const auto it = std::find(names_.begin(), names_.end(), detected_labels_[k]);
    const int color = it != names_.end() ? static_cast<int>(it - names_.begin()) : next_color++;
    ProfileSeries series{detected_labels_[k], color, {}, {}};
    series.values.assign(detections_per_frame_[k].begin(), detections_per_frame_[k].end());
    data.series.push_back(std::move(series));
  }
  return data;
}

void PostsMethod::WriteFiles(const OutputDir& out) const {
  WritePostsPcd(out.Path("posts.pcd"), posts_);
  WritePostsCsv(out.Path("posts.csv"), posts_);
  WriteBeamEndsCsv(out.Path("beam_ends.csv"), posts_);
}

void PostsMethod::Summarize(nlohmann::json& summary, nlohmann::json&) const {
  const PostsReport& r = total_;
  summary["posts"] = {{"boxes", r.boxes},
                      {"beams_cast", r.beams_cast},
                      {"map_hits", r.map_hits},
                      {"depth_fallbacks", r.depth_fallbacks},
                      {"no_post", r.no_post},
                      {"behind_object", r.behind_object},
                      {"posts_placed", r.posts_placed},
                      {"merged", r.merged},
                      {"weakened", r.weakened},
                      {"decay_visited", r.decay_visited},
                      {"removed", r.removed},
                      {"posts_stored", posts_.size()},
                      {"unmatched_detection_rows", unmatched_rows_},
                      {"points_labeled", points_labeled_},
                      {"points_unlabeled", points_unlabeled_},
                      {"points_too_few_samples", points_few_samples_}};
}

std::string PostsMethod::Describe() const {
  return "posts: " + std::to_string(total_.beams_cast) + " beams, " + std::to_string(posts_.size()) + " posts (" +
         std::to_string(total_.merged) + " merged, " + std::to_string(total_.removed) + " removed), " +
         std::to_string(points_labeled_) + " points labeled, " + std::to_string(points_unlabeled_) + " unlabeled (" +
         std::to_string(points_few_samples_) + " of too few depth samples)";
}

std::unique_ptr<LabelingMethod> MakePostsMethod(const MethodContext& context) {
  PostsConfig config = context.config.posts;
  config.influence.threads = context.config.threads;
  return std::make_unique<PostsMethod>(context.intrinsics, config, context.config.voxel_m,
                                       context.labels.unmatched_rows);
}

}  // namespace semap
