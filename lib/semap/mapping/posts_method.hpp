// The posts method: each detector box casts beams into the map, the first
// surface a beam hits becomes a labeled post (posts paper Sec. IV-B), and
// after the last frame every map voxel takes the label whose posts influence
// it most (Sec. IV-C). Writes posts.pcd and posts.csv; Profile() gives the
// detections per label and frame.
#pragma once

#include "semap/mapping/labeling_method.hpp"
#include "semap/mapping/post_map.hpp"
#include "semap/mapping/posts_file.hpp"

namespace semap {

/// The depth samples a voxel needs to take a label in images of
/// `intrinsics`' size: `samples_at_vga` scaled by the image's side relative
/// to 640 x 480 (the square root of the pixel ratio), rounded, at least 1;
/// 0 when samples_at_vga <= 0.
uint32_t MinVoxelSamples(double samples_at_vga, const Intrinsics& intrinsics);

class PostsMethod final : public LabelingMethod {
 public:
  PostsMethod(const Intrinsics& intrinsics, const PostsConfig& config, double voxel_m, int unmatched_rows);

  void AddFrame(const IntegratedFrame& frame, const FrameLabels& labels, const VoxelMap& map) override;
  void Finish(const VoxelMap& map) override;
  const std::vector<std::string>& label_names() const override { return names_; }
  const LabelClouds& label_clouds() const override { return clouds_; }
  void ReplaceLabelClouds(LabelClouds clouds) override { clouds_ = std::move(clouds); }
  std::vector<SupportPoint> Support() const override;
  const DetectionFootprints* Footprints() const override { return &posts_.footprints(); }
  void WriteFiles(const OutputDir& out) const override;
  void Summarize(nlohmann::json& summary, nlohmann::json& labels) const override;
  std::string Describe() const override;
  ProfileData Profile() const override;

  const PostMap& posts() const { return posts_; }
  const PostsReport& total() const { return total_; }
  size_t points_labeled() const { return points_labeled_; }
  size_t points_unlabeled() const { return points_unlabeled_; }

 private:
  Intrinsics intrinsics_;
  PostsConfig config_;
  PostMap posts_;
  PostsReport total_;
  int unmatched_rows_;
  std::vector<std::string> names_;
  LabelClouds clouds_{0};
  size_t points_labeled_ = 0, points_unlabeled_ = 0;
  size_t points_few_samples_ = 0;  ///< unlabeled for too few depth samples (PostsConfig::min_voxel_samples)
  // Boxes per frame of each detected label (profile.png), labels in the order first seen.
  std::vector<std::string> detected_labels_;
  std::vector<std::vector<int>> detections_per_frame_;
  size_t frames_ = 0;
  void CountDetections(const std::vector<BoxDetection>* boxes);
};

std::unique_ptr<LabelingMethod> MakePostsMethod(const MethodContext& context);

}  // namespace semap
