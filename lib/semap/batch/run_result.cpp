#include "semap/batch/run_result.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "semap/base/error.hpp"
#include "semap/eval/map_scores.hpp"
#include "semap/eval/trajectory_eval.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/io/object_records.hpp"
#include "semap/io/trajectory.hpp"

namespace semap {

namespace {

namespace fs = std::filesystem;

RunResult Identity(const ManifestEntry& entry, int index) {
  RunResult r;
  r.index = index;
  r.line = entry.line;
  r.sequence = entry.sequence;
  r.output = entry.output;
  return r;
}

/// frames, seconds and frames_per_s from summary.json.
void ReadSummaryJson(const std::string& path, RunResult& r) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot be read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
    r.frames = j.at("frames").at("integrated").get<int>();
    r.frames_per_s = j.at("frames_per_s").get<double>();
    const nlohmann::json& t = j.at("time_ms");
    double ms = t.at("mapping_total").get<double>() + t.at("write_outputs").get<double>();
    for (const auto& [stage, value] : t.items()) {
      if (stage.rfind("objects_", 0) == 0) ms += value.get<double>();
    }
    r.seconds = ms / 1000.0;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("not a semap map summary: ") + e.what());
  }
}

/// The ATE when the sequence has a ground truth to compare poses.txt with.
std::optional<double> AteOf(const ManifestEntry& entry) {
  const fs::path gt = fs::path(entry.sequence_dir) / "groundtruth.txt";
  const fs::path est = fs::path(entry.out_dir) / "poses.txt";
  if (!fs::is_regular_file(gt) || !fs::is_regular_file(est)) return std::nullopt;
  return EvaluateTrajectory(ReadTumTrajectory(est.string()), ReadTumTrajectory(gt.string())).ate.rmse_m;
}

void ReadScores(const ManifestEntry& entry, RunResult& r) {
  if (!HasSemanticGroundTruth(entry.sequence_dir)) return;
  const MapScores scores = ScoreMapDirectory(entry.out_dir, entry.sequence_dir);
  r.mean_iou = scores.scores.mean_iou;
  for (const ClassScore& c : scores.scores.classes) r.iou_per_class.emplace_back(c.name, c.iou);
}

void ReadObjects(const ManifestEntry& entry, RunResult& r) {
  const fs::path path = fs::path(entry.out_dir) / "objects.json";
  if (!fs::is_regular_file(path)) return;
  std::map<std::string, int> count;
  for (const ObjectRecord& o : ReadObjectsJson(path.string())) ++count[o.label];
  r.objects_per_label.assign(count.begin(), count.end());
}

}  // namespace

RunResult FailedRunResult(const ManifestEntry& entry, int index, const std::string& error) {
  RunResult r = Identity(entry, index);
  r.error = error;
  return r;
}

RunResult ReadRunResult(const ManifestEntry& entry, int index) {
  const std::string why = WhyNotFinished(entry.out_dir, "map");
  if (!why.empty()) return FailedRunResult(entry, index, "output " + entry.output + ": " + why);
  RunResult r = Identity(entry, index);
  try {
    ReadSummaryJson((fs::path(entry.out_dir) / "summary.json").string(), r);
    r.ate_rmse_m = AteOf(entry);
    ReadScores(entry, r);
    ReadObjects(entry, r);
  } catch (const std::exception& e) {
    return FailedRunResult(entry, index, e.what());
  }
  r.ok = true;
  return r;
}

}  // namespace semap
