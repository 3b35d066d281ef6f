#include "semap/registration/loop_closure.hpp"

#include <chrono>

#include "semap/base/error.hpp"
#include "semap/registration/pose_graph.hpp"
#include "semap/registration/tracker.hpp"

namespace semap {

namespace {

// An odometry step that nothing measured (into or out of a failed frame, or
// across a restarted local model): it keeps the frames near each other and
// lets the loop edges place them.
constexpr double kWeakSigmaM = 1.0;
constexpr double kWeakSigmaRad = 1.0;

// Odometry edges of the rows. A registered frame was measured against the
// local model, which holds the frames up to the last registered one (or the
// frame that restarted the model): a strong edge from that frame. Failed
// frames keep the motion prior: weak edges from their predecessor.
std::vector<PoseGraphEdge> OdometryEdges(const std::vector<FrameRegistration>& rows, const LoopClosureConfig& c) {
  std::vector<PoseGraphEdge> edges;
  const auto edge = [&](int from, int to, bool strong) {
    PoseGraphEdge e;
    e.from = from, e.to = to;
    e.T_from_to = rows[from].T_W_C.inverse() * rows[to].T_W_C;
    e.sigma_translation_m = strong ? c.odometry_sigma_m : kWeakSigmaM;
    e.sigma_rotation_rad = strong ? c.odometry_sigma_rad : kWeakSigmaRad;
    edges.push_back(e);
  };
  int anchor = 0;  // the last frame the local model was built up to
  for (int i = 1; i < static_cast<int>(rows.size()); ++i) {
    const FrameRegistration& r = rows[i];
    if (!r.fallback) {
      edge(anchor, i, true);
      if (anchor != i - 1) edge(i - 1, i, false);
      anchor = i;
    } else {
      edge(i - 1, i, false);
      if (r.reseeded) anchor = i;
    }
  }
  return edges;
}

}  // namespace

void Validate(const LoopClosureConfig& c) {
  if (!(c.search_radius_m > 0)) throw UsageError("--loop-radius", "must be > 0 m");
  if (!(c.max_angle_deg > 0 && c.max_angle_deg <= 180)) throw UsageError("--loop-angle", "must be in (0, 180] deg");
  if (c.min_gap_keyframes < 1) throw UsageError("--loop-gap", "must be at least 1");
  if (c.candidates < 1 || c.candidates > 100) throw UsageError("loop candidates", "must be in [1, 100]");
  if (c.min_inliers < 6) throw UsageError("--loop-min-inliers", "must be at least 6");
  if (!(c.max_correction_m > 0)) throw UsageError("--loop-max-correction", "must be > 0 m");
  for (double s : {c.odometry_sigma_m, c.odometry_sigma_rad, c.loop_sigma_m, c.loop_sigma_rad}) {
    if (!(s > 0) || !std::isfinite(s)) throw UsageError("loop closure sigma", "must be > 0");
  }
}

LoopClosureReport CloseLoops(std::vector<FrameRegistration>& rows, const std::vector<LoopEdge>& loops,
                             const LoopClosureConfig& config) {
  LoopClosureReport report;
  report.loops = static_cast<int>(loops.size());
  if (loops.empty() || rows.size() < 2) return report;
  const auto start = std::chrono::steady_clock::now();
  std::vector<PoseGraphEdge> edges = OdometryEdges(rows, config);
  for (const LoopEdge& l : loops) {
    PoseGraphEdge e;
    e.from = l.from, e.to = l.to, e.T_from_to = l.T_from_to, e.loop = true;
    e.sigma_translation_m = config.loop_sigma_m;
    e.sigma_rotation_rad = config.loop_sigma_rad;
    edges.push_back(e);
  }
  std::vector<Eigen::Isometry3d> initial;
  for (const FrameRegistration& r : rows) initial.push_back(r.T_W_C);
  const PoseGraphResult result = OptimizePoseGraph(initial, edges);
  report.optimized = true;
  report.converged = result.converged;
  report.iterations = result.iterations;
  report.initial_cost = result.initial_cost, report.final_cost = result.final_cost;
  for (size_t i = 0; i < rows.size(); ++i) {
    report.max_correction_m =
        std::max(report.max_correction_m, (result.T_W_C[i].translation() - rows[i].T_W_C.translation()).norm());
    rows[i].T_W_C = result.T_W_C[i];
    rows[i].optimized = i > 0;
  }
  report.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace semap
