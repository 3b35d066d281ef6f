#include "semap/mapping/hysteresis_method.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "semap/base/error.hpp"
#include "semap/base/settings.hpp"
#include "semap/base/stopwatch.hpp"
#include "semap/io/csv.hpp"
#include "semap/mapping/pipeline.hpp"

namespace semap {

HysteresisMethod::HysteresisMethod(const HysteresisConfig& config, std::vector<LabelSummary> ranking,
                                   std::vector<std::string> label_names)
    : config_(config),
      ranking_(std::move(ranking)),
      names_(std::move(label_names)),
      clouds_(static_cast<int>(names_.size())),
      open_(names_.size(), false),
      stats_(names_.size()) {}

void HysteresisMethod::AddFrame(const IntegratedFrame& frame, const FrameLabels& labels, const VoxelMap& map) {
  // One probability per label, or a caller's bug (not an input error).
  if (labels.probabilities.size() != static_cast<Eigen::Index>(clouds_.num_labels())) {
    throw Error("HysteresisMethod::AddFrame: " + std::to_string(labels.probabilities.size()) +
                                " probabilities for " + std::to_string(clouds_.num_labels()) + " labels");
  }
  std::vector<int> to_crop;
  for (int l = 0; l < clouds_.num_labels(); ++l) {
    bool open = open_[l];
    const LabelAction action = StepHysteresis(open, labels.probabilities[l], config_);
    if (open && !open_[l]) ++stats_[l].cycles;
    open_[l] = open;
    if (action == LabelAction::kAdd) {
      clouds_.Add(l, frame.touched, map);
      ++stats_[l].frames_added;
    } else if (action == LabelAction::kCrop) {
      to_crop.push_back(l);
    }
  }
  profile_.push_back({frame.image.timestamp, labels.probabilities, open_});
  if (to_crop.empty()) return;
  // Crop the leaving labels with the frame's bounding box (Sec. III-C).
  const CropRegion region = config_.crop == CropBox::kObb
                                ? RegionOf(frame.cloud.bounds_C, frame.T_W_C.cast<float>())
                                : RegionOf(frame.cloud.bounds_W, Eigen::Isometry3f::Identity());
  Stopwatch watch;
  CropReport report;
  points_cropped_ += clouds_.Crop(to_crop, region, map, &report);
  crop_voxels_checked_ += report.voxels_checked;
  crop_ms_ += watch.Lap();
  ++crop_calls_;
  for (int l : to_crop) ++stats_[l].crops;
}

void HysteresisMethod::WriteFiles(const OutputDir& out) const {
  WriteFileAtomic(out.Path("labels_selected.csv"), [&](std::ostream& os) {
    os << "label,summed_probability,selected\n";
    char buf[64];
    for (const auto& s : ranking_) {
      std::snprintf(buf, sizeof buf, "%.6f", s.summed_probability);
      os << CsvField(s.name) << "," << buf << "," << (s.selected ? 1 : 0) << "\n";
    }
  });
  WriteFileAtomic(out.Path("profile.csv"), [&](std::ostream& os) {
    os << "timestamp";
    for (const auto& name : names_) os << "," << CsvField(name) << "," << CsvField(name + " open");
    os << "\n";
    char buf[64];
    for (const auto& row : profile_) {
      std::snprintf(buf, sizeof buf, "%.6f", row.timestamp);
      os << buf;
      for (Eigen::Index l = 0; l < row.probabilities.size(); ++l) {
        std::snprintf(buf, sizeof buf, ",%.6f,%d", row.probabilities[l], row.open[l] ? 1 : 0);
        os << buf;
      }
      os << "\n";
    }
  });
}

ProfileData HysteresisMethod::Profile() const {
  ProfileData data;
  data.title = "Label probability per frame (hysteresis, Th1 " + FormatReal(config_.th1) + ", Th2 " +
               FormatReal(config_.th2) + ")";
  data.value_name = "probability";
  data.y_max = 1.0;
  data.levels = {{"Th1 " + FormatReal(config_.th1), config_.th1}, {"Th2 " + FormatReal(config_.th2), config_.th2}};
  for (size_t f = 0; f < profile_.size(); ++f) data.frames_x.push_back(static_cast<double>(f));
  for (int l = 0; l < static_cast<int>(names_.size()); ++l) {
    ProfileSeries series{names_[l], l, {}, {}};
    for (const ProfileRow& row : profile_) {
      series.values.push_back(row.probabilities[l]);
      series.open.push_back(row.open[l]);
    }
    data.series.push_back(std::move(series));
  }
  return data;
}

void HysteresisMethod::Summarize(nlohmann::json& summary, nlohmann::json& labels) const {
  for (size_t l = 0; l < stats_.size(); ++l) {
    labels[l]["frames_added"] = stats_[l].frames_added;
    labels[l]["cycles"] = stats_[l].cycles;
    labels[l]["crops"] = stats_[l].crops;
  }
  summary["hysteresis"] = {
      {"points_cropped", points_cropped_}, {"crop_calls", crop_calls_}, {"crop_voxels_checked", crop_voxels_checked_}};
}

std::vector<std::pair<std::string, double>> HysteresisMethod::Timings() const { return {{"crop", crop_ms_}}; }

std::unique_ptr<LabelingMethod> MakeHysteresisMethod(const MethodContext& context) {
  return std::make_unique<HysteresisMethod>(context.config.hysteresis, context.labels.ranking,
                                            context.labels.selected);
}

}  // namespace semap
