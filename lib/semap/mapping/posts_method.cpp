#include "semap/mapping/posts_method.hpp"

#include <nlohmann/json.hpp>

#include "semap/mapping/pipeline.hpp"

namespace semap {

PostsMethod::PostsMethod(const Intrinsics& intrinsics, const PostsConfig& config, double voxel_m,
                         int unmatched_rows)
    : intrinsics_(intrinsics), config_(config), posts_(config, voxel_m), unmatched_rows_(unmatched_rows) {}

void PostsMethod::AddFrame(const IntegratedFrame& frame, const FrameLabels& labels, const VoxelMap& map) {
  if (!labels.boxes) return;
  total_ += posts_.AddFrame(map, frame.image, frame.T_W_C, intrinsics_, *labels.boxes);
}

void PostsMethod::Finish(const VoxelMap& map) {
  // Every map point takes the label of strongest post influence (Sec. IV-C).
  std::vector<Eigen::Vector3f> points_W(map.size());
  for (uint32_t v = 0; v < map.size(); ++v) points_W[v] = map.Position(v);
  const Labeling labeling = LabelPoints(points_W, posts_, config_.influence);
  names_ = posts_.labels();
  clouds_ = LabelClouds(static_cast<int>(names_.size()));
  std::vector<std::vector<uint32_t>> members(names_.size());
  for (uint32_t v = 0; v < labeling.labels.size(); ++v) {
    if (labeling.labels[v] >= 0) members[labeling.labels[v]].push_back(v);
  }
  for (size_t l = 0; l < members.size(); ++l) clouds_.Add(static_cast<int>(l), members[l], map);
  points_labeled_ = labeling.labeled;
  points_unlabeled_ = map.size() - labeling.labeled;
}

void PostsMethod::WriteFiles(const OutputDir& out) const {
  WritePostsPcd(out.Path("posts.pcd"), posts_);
  WritePostsCsv(out.Path("posts.csv"), posts_);
}

void PostsMethod::Summarize(nlohmann::json& summary, nlohmann::json&) const {
  const PostsReport& r = total_;
  summary["posts"] = {{"boxes", r.boxes},
                      {"beams_cast", r.beams_cast},
                      {"map_hits", r.map_hits},
                      {"depth_fallbacks", r.depth_fallbacks},
                      {"no_post", r.no_post},
                      {"posts_placed", r.posts_placed},
                      {"merged", r.merged},
                      {"weakened", r.weakened},
                      {"removed", r.removed},
                      {"posts_stored", posts_.size()},
                      {"unmatched_detection_rows", unmatched_rows_},
                      {"points_labeled", points_labeled_},
                      {"points_unlabeled", points_unlabeled_}};
}

std::string PostsMethod::Describe() const {
  return "posts: " + std::to_string(total_.beams_cast) + " beams, " + std::to_string(posts_.size()) + " posts (" +
         std::to_string(total_.merged) + " merged, " + std::to_string(total_.removed) + " removed), " +
         std::to_string(points_labeled_) + " points labeled, " + std::to_string(points_unlabeled_) + " unlabeled";
}

std::unique_ptr<LabelingMethod> MakePostsMethod(const MethodContext& context) {
  PostsConfig config = context.config.posts;
  config.influence.threads = context.config.threads;
  return std::make_unique<PostsMethod>(context.intrinsics, config, context.config.voxel_m,
                                       context.labels.unmatched_rows);
}

}  // namespace semap
