// The hysteresis method of Escalona et al.: per selected label, a cycle opens
// at Th1 and stays open while the label's probability exceeds Th2 (Algorithm
// 1); frames inside a cycle add their voxels to the label's cloud, and a
// label leaving the view has its cloud cropped by the frame's bounding box
// (Sec. III-C). Writes labels_selected.csv (Table I) and profile.csv (Fig. 3),
// whose series Profile() hands to profile.png.
#pragma once

#include "semap/mapping/hysteresis.hpp"
#include "semap/mapping/labeling_method.hpp"

namespace semap {

/// Per-label counters over the sequence.
struct LabelStats {
  int frames_added = 0;
  int crops = 0;
  int cycles = 0;  ///< cycles opened
};

/// One row of profile.csv.
struct ProfileRow {
  double timestamp = 0.0;         ///< [s]
  Eigen::VectorXf probabilities;  ///< renormalized, selected labels
  std::vector<bool> open;         ///< cycle open after the frame
};

class HysteresisMethod final : public LabelingMethod {
 public:
  HysteresisMethod(const HysteresisConfig& config, std::vector<LabelSummary> ranking,
                   std::vector<std::string> label_names);

  void AddFrame(const IntegratedFrame& frame, const FrameLabels& labels, const VoxelMap& map) override;
  void Finish(const VoxelMap&) override {}
  const std::vector<std::string>& label_names() const override { return names_; }
  const LabelClouds& label_clouds() const override { return clouds_; }
  void ReplaceLabelClouds(LabelClouds clouds) override { clouds_ = std::move(clouds); }
  void WriteFiles(const OutputDir& out) const override;
  void Summarize(nlohmann::json& summary, nlohmann::json& labels) const override;
  std::string Describe() const override { return ""; }
  std::vector<std::pair<std::string, double>> Timings() const override;
  ProfileData Profile() const override;

  const std::vector<LabelStats>& label_stats() const { return stats_; }
  /// Whether each label's cycle is open after the last frame.
  const std::vector<bool>& cycle_open() const { return open_; }
  const std::vector<ProfileRow>& profile() const { return profile_; }

 private:
  HysteresisConfig config_;
  std::vector<LabelSummary> ranking_;
  std::vector<std::string> names_;
  LabelClouds clouds_;
  std::vector<bool> open_;
  std::vector<LabelStats> stats_;
  std::vector<ProfileRow> profile_;
  size_t points_cropped_ = 0;  ///< label-cloud memberships removed by crops
  size_t crop_calls_ = 0;      ///< crops run (frames where a label left the view)
  size_t crop_voxels_checked_ = 0;  ///< member voxels whose position a crop tested (CropReport)
  double crop_ms_ = 0.0;       ///< time spent in them [ms]
};

std::unique_ptr<LabelingMethod> MakeHysteresisMethod(const MethodContext& context);

}  // namespace semap
