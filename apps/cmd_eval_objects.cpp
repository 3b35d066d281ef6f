// semap eval objects: object instances of a map (objects.json) against a
// synthetic sequence's observed instances (gt_objects.json): counts per
// label and centroid errors of the matched pairs.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli.hpp"
#include "semap/base/error.hpp"
#include "semap/eval/map_alignment.hpp"
#include "semap/eval/object_eval.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/io/object_records.hpp"
#include "semap/io/trajectory.hpp"

namespace semap::cli {

namespace {

/// --align auto moves the prediction when a pose of poses.txt differs from
/// groundtruth.txt by more than this (eval semantic's default --tolerance) [m].
constexpr double kAlignToleranceM = 0.03;

nlohmann::json ScoreJson(const LabelObjectScore& s) {
  nlohmann::json j = {{"label", s.label},
                      {"gt", s.gt},
                      {"gt_small", s.gt_small},
                      {"predicted", s.predicted},
                      {"count_error", s.count_error},
                      {"matched", s.matched},
                      {"matched_small", s.matched_small},
                      {"missed", s.missed},
                      {"extra", s.extra},
                      {"mean_centroid_error_m", s.mean_centroid_error_m},
                      {"max_centroid_error_m", s.max_centroid_error_m}};
  j["matches"] = nlohmann::json::array();
  for (const ObjectMatch& m : s.matches) {
    j["matches"].push_back({{"pred_id", m.pred_id},
                            {"gt_id", m.gt_id},
                            {"small", m.small},
                            {"centroid_error_m", m.centroid_error_m}});
  }
  return j;
}

void PrintRow(const LabelObjectScore& s) {
  std::printf("%-16s %5d %6d %6d %+6d %7d %6d %6d %8.3f %8.3f\n", s.label.c_str(), s.gt, s.gt_small, s.predicted,
              s.count_error, s.matched, s.missed, s.extra, s.mean_centroid_error_m, s.max_centroid_error_m);
}

}  // namespace

int RunEvalObjects(int argc, char** argv) {
  const Command command{
      "eval objects", "semap eval objects --pred OUT_DIR --gt SEQ_DIR [options]",
      "  semap synth /tmp/seq --scene open-office --trajectory walk --frames 90 --rate 5\n"
      "  semap eval objects --pred /tmp/map --gt /tmp/seq\n"
      "  semap eval objects --pred /tmp/map --gt /tmp/seq --match-distance 0.3 --json /tmp/objects.json\n"};
  std::string pred_dir, gt_dir, json_path, align = "auto";
  ObjectEvalConfig config;
  double max_dt_s = 0.02;
  po::options_description options("Object evaluation options");
  options.add_options()
      ("pred", po::value(&pred_dir)->required()->value_name("OUT_DIR"),
       "directory with objects.json (and poses.txt for --align)")
      ("gt", po::value(&gt_dir)->required()->value_name("SEQ_DIR"),
       "sequence with gt_objects.json and groundtruth.txt (written by semap synth)")
      ("min-voxels", Bound(&config.min_voxels),
       "ground-truth instances seen with fewer voxels are small: a prediction may match one, missing one is no "
       "error [voxels]")
      ("match-distance", Bound(&config.match_distance_m),
       "largest centroid distance of a predicted and a ground-truth instance that match (optimal assignment "
       "per label) [m]")
      ("align", Bound(&align),
       "auto: when OUT_DIR/poses.txt is in another frame than groundtruth.txt (a pose differs by more than "
       "3 cm), move the predicted instances by the rigid alignment of the two first; none: never")
      ("max-dt", Bound(&max_dt_s), "pose association window for --align [s]")
      ("json", po::value(&json_path)->value_name("FILE"), "also write the figures as JSON");
  po::positional_options_description positional;
  po::variables_map vm;
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;
  Validate(config);
  if (!(max_dt_s > 0.0)) throw UsageError("--max-dt", "must be positive");
  const AlignMode align_mode = ParseAlignMode(align);

  // The --json file is checked before the work: semap replaces only its own outputs.
  if (!json_path.empty()) RequireReplaceableFile(json_path, "eval objects", "--json");
  namespace fs = std::filesystem;
  std::vector<ObjectRecord> predicted = ReadObjectsJson((fs::path(pred_dir) / "objects.json").string());
  const GroundTruthObjects gt = ReadGroundTruthObjectsJson((fs::path(gt_dir) / "gt_objects.json").string());

  // The instances in the ground truth's frame (ICP maps start at the first camera).
  MapAlignment alignment;
  const std::string poses_path = (fs::path(pred_dir) / "poses.txt").string();
  const std::string gt_poses_path = (fs::path(gt_dir) / "groundtruth.txt").string();
  if (align_mode == AlignMode::kNone) {
    alignment.reason = "--align none";
  } else if (!fs::exists(poses_path) || !fs::exists(gt_poses_path)) {
    alignment.reason = "no " + (fs::exists(poses_path) ? gt_poses_path : poses_path) + " to align by";
  } else {
    alignment = AlignMapToGroundtruth(ReadTumTrajectory(poses_path), ReadTumTrajectory(gt_poses_path), align_mode,
                                      kAlignToleranceM, max_dt_s);
  }
  if (alignment.applied) {
    for (ObjectRecord& o : predicted) o = Transformed(o, alignment.T_gt_map);
  }

  const ObjectScores scores = EvaluateObjects(predicted, gt.objects, config);

  std::printf("%-16s %5s %6s %6s %6s %7s %6s %6s %8s %8s\n", "label", "gt", "small", "pred", "count", "matched",
              "missed", "extra", "mean_m", "max_m");
  for (const LabelObjectScore& s : scores.labels) PrintRow(s);
  PrintRow(scores.total);
  std::printf("sum of |count error| %d; ground truth: >= %d voxels of %.3g m; match within %.3g m (optimal "
              "assignment per label)\n",
              scores.abs_count_error, config.min_voxels, gt.voxel_m, config.match_distance_m);
  const Eigen::Vector3d t = alignment.T_gt_map.translation();
  const double angle_deg = Eigen::AngleAxisd(alignment.T_gt_map.rotation()).angle() * 180.0 / M_PI;
  if (alignment.applied) {
    std::printf("aligned the instances to the ground truth (%s; %d poses): t = (%.3f, %.3f, %.3f) m, rotation "
                "%.2f deg, ATE %.3f m\n", alignment.reason.c_str(), alignment.associated, t.x(), t.y(), t.z(),
                angle_deg, alignment.ate_rmse_m);
  } else {
    std::printf("not aligned: %s\n", alignment.reason.c_str());
  }

  if (!json_path.empty()) {
    nlohmann::json j;
    j["pred"] = pred_dir;
    j["gt"] = gt_dir;
    j["min_voxels"] = config.min_voxels;
    j["match_distance_m"] = config.match_distance_m;
    j["gt_voxel_m"] = gt.voxel_m;
    j["abs_count_error"] = scores.abs_count_error;
    j["total"] = ScoreJson(scores.total);
    j["total"].erase("matches");
    j["labels"] = nlohmann::json::array();
    for (const LabelObjectScore& s : scores.labels) j["labels"].push_back(ScoreJson(s));
    const Eigen::Quaterniond q(alignment.T_gt_map.rotation());
    j["alignment"] = {{"applied", alignment.applied},     {"reason", alignment.reason},
                      {"associated_poses", alignment.associated},
                      {"offset_max_m", alignment.offset_max_m}, {"ate_rmse_m", alignment.ate_rmse_m},
                      {"T_gt_map", {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}}};
    WriteOwnedFile(json_path, "eval objects", j.dump(2) + "\n", "--json");
  }
  return kOk;
}

}  // namespace semap::cli
