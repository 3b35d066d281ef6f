#include "semap/eval/trajectory_eval.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "semap/base/error.hpp"

namespace semap {

void Validate(const TrajectoryEvalConfig& c) {
  if (!(c.max_dt_s >= 0) || !std::isfinite(c.max_dt_s)) throw UsageError("--max-dt", "must be >= 0 s");
  if (!(c.rpe_delta_s > 0) || !std::isfinite(c.rpe_delta_s)) throw UsageError("--delta", "must be > 0 s");
}

std::vector<std::pair<int, int>> AssociatePoses(const Trajectory& est, const Trajectory& gt,
                                                double max_dt_s) {
  // Candidate pairs within the window, then greedy by smallest |dt|.
  struct Candidate {
    double dt;
    int e, g;
  };
  std::vector<Candidate> candidates;
  for (int e = 0; e < static_cast<int>(est.size()); ++e) {
    const double t = est[e].timestamp;
    auto it = std::lower_bound(gt.begin(), gt.end(), t - max_dt_s,
                               [](const StampedPose& p, double time) { return p.timestamp < time; });
    for (; it != gt.end() && it->timestamp <= t + max_dt_s; ++it) {
      candidates.push_back({std::abs(it->timestamp - t), e, static_cast<int>(it - gt.begin())});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.dt < b.dt; });
  std::vector<char> used_e(est.size(), 0), used_g(gt.size(), 0);
  std::vector<std::pair<int, int>> pairs;
  for (const auto& c : candidates) {
    if (used_e[c.e] || used_g[c.g]) continue;
    used_e[c.e] = used_g[c.g] = 1;
    pairs.emplace_back(c.e, c.g);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

namespace {

double Rmse(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / v.size());
}

AteResult ComputeAte(const std::vector<Eigen::Vector3d>& p_est, const std::vector<Eigen::Vector3d>& p_gt) {
  const int n = static_cast<int>(p_est.size());
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (int i = 0; i < n; ++i) src.col(i) = p_est[i], dst.col(i) = p_gt[i];
  AteResult ate;
  // Umeyama (1991) without scale = Horn's closed form used by TUM's evaluate_ate.py.
  ate.T_gt_est.matrix() = Eigen::umeyama(src, dst, false);
  std::vector<double> errors(n);
  for (int i = 0; i < n; ++i) errors[i] = (ate.T_gt_est * p_est[i] - p_gt[i]).norm();
  ate.rmse_m = Rmse(errors);
  double sum = 0;
  for (double e : errors) sum += e;
  ate.mean_m = sum / n;
  ate.max_m = *std::max_element(errors.begin(), errors.end());
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  ate.median_m = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  return ate;
}

RpeResult ComputeRpe(const std::vector<double>& t, const std::vector<Eigen::Isometry3d>& est,
                     const std::vector<Eigen::Isometry3d>& gt, double delta_s) {
  RpeResult rpe;
  std::vector<double> trans, rot;
  const int n = static_cast<int>(t.size());
  for (int i = 0; i < n; ++i) {
    const double target = t[i] + delta_s;
    const auto it = std::lower_bound(t.begin() + i, t.end(), target);
    int j = -1;
    double best = 0.1 * delta_s;  // tolerated offset from the delta
    for (auto c : {it - 1, it}) {
      if (c <= t.begin() + i || c >= t.end()) continue;
      const double off = std::abs(*c - target);
      if (off <= best) best = off, j = static_cast<int>(c - t.begin());
    }
    if (j < 0) continue;
    const double dt = t[j] - t[i];
    const Eigen::Isometry3d E = (gt[i].inverse() * gt[j]).inverse() * (est[i].inverse() * est[j]);
    trans.push_back(E.translation().norm() / dt);
    rot.push_back(Eigen::AngleAxisd(E.rotation()).angle() * 180.0 / M_PI / dt);
  }
  rpe.pairs = static_cast<int>(trans.size());
  rpe.trans_rmse_m_per_s = Rmse(trans);
  rpe.rot_rmse_deg_per_s = Rmse(rot);
  return rpe;
}

}  // namespace

TrajectoryEvaluation EvaluateTrajectory(const Trajectory& estimated, const Trajectory& groundtruth,
                                        const TrajectoryEvalConfig& config) {
  Validate(config);
  TrajectoryEvaluation result;
  result.estimated_poses = static_cast<int>(estimated.size());
  result.groundtruth_poses = static_cast<int>(groundtruth.size());
  const auto pairs = AssociatePoses(estimated, groundtruth, config.max_dt_s);
  result.associated = static_cast<int>(pairs.size());
  if (pairs.size() < 3) {
    throw Error("only " + std::to_string(pairs.size()) +
                " estimated poses have a ground-truth pose within max_dt " +
                std::to_string(config.max_dt_s) + " s; at least 3 are needed");
  }
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p_est, p_gt;
  std::vector<Eigen::Isometry3d> T_est, T_gt;
  for (const auto& [e, g] : pairs) {
    t.push_back(estimated[e].timestamp);
    T_est.push_back(estimated[e].T_W_C);
    T_gt.push_back(groundtruth[g].T_W_C);
    p_est.push_back(estimated[e].T_W_C.translation());
    p_gt.push_back(groundtruth[g].T_W_C.translation());
  }
  result.ate = ComputeAte(p_est, p_gt);
  result.rpe = ComputeRpe(t, T_est, T_gt, config.rpe_delta_s);
  return result;
}

}  // namespace semap
