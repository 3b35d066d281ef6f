// semap eval trajectory: ATE and RPE of an estimated TUM trajectory against
// ground truth (TUM RGB-D benchmark conventions), as a table and JSON.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/io/trajectory.hpp"
#include "semap/eval/trajectory_eval.hpp"

namespace semap::cli {

namespace {

nlohmann::json ToJson(const TrajectoryEvaluation& r, const TrajectoryEvalConfig& config,
                      const std::string& est, const std::string& gt) {
  nlohmann::json j;
  j["estimated"] = est;
  j["groundtruth"] = gt;
  j["max_dt_s"] = config.max_dt_s;
  j["rpe_delta_s"] = config.rpe_delta_s;
  j["estimated_poses"] = r.estimated_poses;
  j["groundtruth_poses"] = r.groundtruth_poses;
  j["associated"] = r.associated;
  j["ate"] = {{"rmse_m", r.ate.rmse_m},
              {"mean_m", r.ate.mean_m},
              {"median_m", r.ate.median_m},
              {"max_m", r.ate.max_m}};
  nlohmann::json T = nlohmann::json::array();
  for (int row = 0; row < 4; ++row) {
    T.push_back({r.ate.T_gt_est(row, 0), r.ate.T_gt_est(row, 1), r.ate.T_gt_est(row, 2),
                 r.ate.T_gt_est(row, 3)});
  }
  j["ate"]["T_gt_est"] = T;
  j["rpe"] = {{"pairs", r.rpe.pairs},
              {"trans_rmse_m_per_s", r.rpe.trans_rmse_m_per_s},
              {"rot_rmse_deg_per_s", r.rpe.rot_rmse_deg_per_s}};
  return j;
}

void PrintTable(const TrajectoryEvaluation& r, const TrajectoryEvalConfig& config) {
  std::printf("poses: %d estimated, %d ground truth, %d associated (max dt %.3f s)\n",
              r.estimated_poses, r.groundtruth_poses, r.associated, config.max_dt_s);
  std::printf("%-28s %12s\n", "metric", "value");
  std::printf("%-28s %12.4f\n", "ATE RMSE [m]", r.ate.rmse_m);
  std::printf("%-28s %12.4f\n", "ATE mean [m]", r.ate.mean_m);
  std::printf("%-28s %12.4f\n", "ATE median [m]", r.ate.median_m);
  std::printf("%-28s %12.4f\n", "ATE max [m]", r.ate.max_m);
  if (r.rpe.pairs > 0) {
    std::printf("%-28s %12.4f\n", "RPE trans RMSE [m/s]", r.rpe.trans_rmse_m_per_s);
    std::printf("%-28s %12.4f\n", "RPE rot RMSE [deg/s]", r.rpe.rot_rmse_deg_per_s);
    std::printf("%-28s %12d\n", "RPE pairs", r.rpe.pairs);
  } else {
    std::printf("%-28s %12s\n", "RPE", "n/a (trajectory shorter than the delta)");
  }
}

}  // namespace

int RunEvalTrajectory(int argc, char** argv) {
  const Command command{
      "eval trajectory", "semap eval trajectory --est poses.txt --gt groundtruth.txt [options]",
      "  semap eval trajectory --est out/poses.txt --gt data/sample/groundtruth.txt\n"
      "  semap eval trajectory --est poses.txt --gt groundtruth.txt --max-dt 0.01 --json ate.json\n"};
  std::string est_path, gt_path, json_path;
  TrajectoryEvalConfig config;
  po::options_description options("Trajectory evaluation (TUM RGB-D conventions)");
  options.add_options()
      ("est", po::value(&est_path)->required()->value_name("FILE"),
       "estimated trajectory, TUM format (timestamp tx ty tz qx qy qz qw, camera to world)")
      ("gt", po::value(&gt_path)->required()->value_name("FILE"), "ground-truth trajectory, TUM format")
      ("max-dt", Bound(&config.max_dt_s)->value_name("S"),
       "association window between estimated and ground-truth timestamps [s]")
      ("delta", Bound(&config.rpe_delta_s)->value_name("S"),
       "time delta of the relative pose error [s]")
      ("json", po::value(&json_path)->value_name("FILE"), "also write the figures as JSON");
  po::variables_map vm;
  if (!Parse(command, options, {}, argc, argv, vm)) return kOk;
  // The --json file is checked before the work: semap replaces only its own outputs.
  if (!json_path.empty()) RequireReplaceableFile(json_path, "eval trajectory", "--json");
  Validate(config);

  const Trajectory est = ReadTumTrajectory(est_path);
  const Trajectory gt = ReadTumTrajectory(gt_path);
  const TrajectoryEvaluation result = EvaluateTrajectory(est, gt, config);
  PrintTable(result, config);
  if (!json_path.empty()) {
    const std::string text = ToJson(result, config, est_path, gt_path).dump(2) + "\n";
    WriteOwnedFile(json_path, "eval trajectory", text, "--json");
  }
  return kOk;
}

}  // namespace semap::cli
