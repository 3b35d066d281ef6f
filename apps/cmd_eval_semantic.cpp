// semap eval semantic: per-class precision / recall / IoU of a labeled map
// against a synthetic sequence's ground truth.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <string>

#include "cli.hpp"
#include "semap/eval/map_scores.hpp"
#include "semap/io/atomic_file.hpp"

namespace semap::cli {

int RunEvalSemantic(int argc, char** argv) {
  const Command command{
      "eval semantic", "semap eval semantic --pred OUT_DIR --gt SEQ_DIR [options]",
      "  semap synth /tmp/seq && semap map /tmp/seq --out /tmp/map\n"
      "  semap eval semantic --pred /tmp/map --gt /tmp/seq\n"
      "  semap eval semantic --pred /tmp/map --gt /tmp/seq --tolerance 0.05 --json /tmp/scores.json\n"
      "  semap eval semantic --pred /tmp/icp-map --gt /tmp/seq --align none   # score in the map's own frame\n"};
  std::string pred_dir, gt_dir, json_path, align = "auto";
  MapScoreConfig config;
  po::options_description options("Semantic evaluation options");
  options.add_options()
      ("pred", po::value(&pred_dir)->required()->value_name("OUT_DIR"),
       "output of semap map (map.pcd + classes.txt)")
      ("gt", po::value(&gt_dir)->required()->value_name("SEQ_DIR"),
       "sequence with ground truth (gt_labels.pcd + gt_classes.txt, written by semap synth)")
      ("tolerance", Bound(&config.tolerance_m),
       "voxel size of the comparison; a voxel matches within its 3x3x3 neighbourhood [m]")
      ("align", Bound(&align),
       "auto: when the map's poses.txt is in another frame than the sequence's groundtruth.txt (a pose differs by "
       "more than --tolerance), move the map by their rigid alignment first; none: never")
      ("max-dt", Bound(&config.max_dt_s), "pose association window for --align [s]")
      ("json", po::value(&json_path)->value_name("FILE"), "also write the scores as JSON");
  po::positional_options_description positional;
  po::variables_map vm;
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;
  Validate(config);
  config.align = ParseAlignMode(align);

  // The --json file is checked before the work: semap replaces only its own outputs.
  if (!json_path.empty()) RequireReplaceableFile(json_path, "eval semantic", "--json");
  const MapScores result = ScoreMapDirectory(pred_dir, gt_dir, config);
  const SemanticScores& scores = result.scores;
  const MapAlignment& alignment = result.alignment;

  std::printf("%-20s %10s %10s %9s %9s %9s\n", "class", "predicted", "gt", "precision", "recall", "IoU");
  for (const ClassScore& s : scores.classes) {
    std::printf("%-20s %10zu %10zu %9.3f %9.3f %9.3f\n", s.name.c_str(), s.predicted_voxels, s.gt_voxels,
                s.precision, s.recall, s.iou);
  }
  std::printf("mean IoU %.3f over %d classes (tolerance %.3f m)\n", scores.mean_iou, scores.scored_classes,
              scores.tolerance_m);
  const Eigen::Vector3d t = alignment.T_gt_map.translation();
  const double angle_deg = Eigen::AngleAxisd(alignment.T_gt_map.rotation()).angle() * 180.0 / M_PI;
  if (alignment.applied) {
    std::printf("aligned the map to the ground truth (%s; %d poses): t = (%.3f, %.3f, %.3f) m, rotation %.2f deg, "
                "ATE %.3f m\n", alignment.reason.c_str(), alignment.associated, t.x(), t.y(), t.z(), angle_deg,
                alignment.ate_rmse_m);
  } else {
    std::printf("not aligned: %s\n", alignment.reason.c_str());
  }
  for (const std::string& name : scores.unmatched_predicted) {
    std::printf("predicted class '%s' has no ground truth\n", name.c_str());
  }

  if (!json_path.empty()) {
    nlohmann::json j;
    j["pred"] = pred_dir;
    j["gt"] = gt_dir;
    j["tolerance_m"] = scores.tolerance_m;
    j["mean_iou"] = scores.mean_iou;
    j["scored_classes"] = scores.scored_classes;
    j["unmatched_predicted"] = scores.unmatched_predicted;
    j["ignored_points"] = scores.ignored_points;
    const Eigen::Quaterniond q(alignment.T_gt_map.rotation());
    j["alignment"] = {{"applied", alignment.applied},     {"reason", alignment.reason},
                      {"associated_poses", alignment.associated},
                      {"offset_max_m", alignment.offset_max_m}, {"ate_rmse_m", alignment.ate_rmse_m},
                      {"T_gt_map", {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}}};
    j["classes"] = nlohmann::json::array();
    for (const ClassScore& s : scores.classes) {
      j["classes"].push_back({{"name", s.name},
                              {"predicted_voxels", s.predicted_voxels},
                              {"gt_voxels", s.gt_voxels},
                              {"precision", s.precision},
                              {"recall", s.recall},
                              {"iou", s.iou}});
    }
    WriteOwnedFile(json_path, "eval semantic", j.dump(2) + "\n", "--json");
  }
  return kOk;
}

}  // namespace semap::cli
