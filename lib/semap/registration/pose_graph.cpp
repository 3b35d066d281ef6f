#include "semap/registration/pose_graph.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <memory>
#include <string>

#include "semap/base/error.hpp"

namespace semap {

namespace {

// The relative-pose error of one edge, the standard pose-graph residual
// (Grisetti et al., "A Tutorial on Graph-Based SLAM", IEEE ITS Magazine 2010,
// Sec. III-IV; Ceres' slam/pose_graph_3d example): with estimates (q_a, t_a)
// of `from` and (q_b, t_b) of `to` and the measurement (q_ab, t_ab),
//   r = [ (R_a^T (t_b - t_a) - t_ab) / sigma_t ;  2 vec(q_ab^-1 q_a^-1 q_b) / sigma_r ].
// 2 vec(q) is the rotation vector to first order; q and -q are one rotation,
// so the error quaternion is taken with w >= 0 (the shorter way round).
struct RelativePoseError {
  Eigen::Vector3d t_ab;
  Eigen::Quaterniond q_ab_inverse;
  double inverse_sigma_t, inverse_sigma_r;

  template <typename T>
  bool operator()(const T* q_a_data, const T* t_a_data, const T* q_b_data, const T* t_b_data, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_a(q_a_data), q_b(q_b_data);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_a(t_a_data), t_b(t_b_data);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r.template head<3>() = (q_a.conjugate() * (t_b - t_a) - t_ab.cast<T>()) * T(inverse_sigma_t);
    const Eigen::Quaternion<T> q_error = q_ab_inverse.cast<T>() * q_a.conjugate() * q_b;
    const T sign = q_error.w() < T(0) ? T(-1) : T(1);
    r.template tail<3>() = q_error.vec() * (sign * T(2 * inverse_sigma_r));
    return true;
  }
};

bool IsFinite(const Eigen::Isometry3d& T) { return T.matrix().allFinite(); }

void CheckInput(const std::vector<Eigen::Isometry3d>& initial_T_W_C, const std::vector<PoseGraphEdge>& edges) {
  const int n = static_cast<int>(initial_T_W_C.size());
  for (int i = 0; i < n; ++i) {
    if (!IsFinite(initial_T_W_C[i])) throw Error("pose graph: initial pose " + std::to_string(i) + " is not finite");
  }
  for (size_t k = 0; k < edges.size(); ++k) {
    const PoseGraphEdge& e = edges[k];
    const std::string name = "pose graph edge " + std::to_string(k) + " (" + std::to_string(e.from) + " -> " +
                             std::to_string(e.to) + "): ";
    if (e.from < 0 || e.from >= n || e.to < 0 || e.to >= n) {
      throw Error(name + "pose index out of range [0, " + std::to_string(n) + ")");
    }
    if (e.from == e.to) throw Error(name + "from == to");
    if (!IsFinite(e.T_from_to)) throw Error(name + "measurement is not finite");
    if (!(e.sigma_translation_m > 0 && std::isfinite(e.sigma_translation_m)) ||
        !(e.sigma_rotation_rad > 0 && std::isfinite(e.sigma_rotation_rad))) {
      throw Error(name + "sigmas must be finite and > 0");
    }
  }
}

}  // namespace

void Validate(const PoseGraphConfig& config) {
  if (config.max_iterations < 0) throw UsageError("max_iterations", "must be >= 0");
  if (!(config.loop_huber >= 0 && std::isfinite(config.loop_huber))) {
    throw UsageError("loop_huber", "must be >= 0 sigma (0 = no robust loss)");
  }
  if (config.threads < 1) throw UsageError("threads", "must be >= 1");
  if (!(config.function_tolerance >= 0 && config.function_tolerance < 1)) {
    throw UsageError("function_tolerance", "must be in [0, 1)");
  }
}

PoseGraphResult OptimizePoseGraph(const std::vector<Eigen::Isometry3d>& initial_T_W_C,
                                  const std::vector<PoseGraphEdge>& edges, const PoseGraphConfig& config) {
  Validate(config);
  CheckInput(initial_T_W_C, edges);
  PoseGraphResult result;
  result.T_W_C = initial_T_W_C;
  if (edges.empty()) {
    result.converged = true;
    return result;
  }

  // Poses as quaternion (x, y, z, w: EigenQuaternionManifold's order) and translation.
  const size_t n = initial_T_W_C.size();
  std::vector<Eigen::Quaterniond> q(n);
  std::vector<Eigen::Vector3d> t(n);
  for (size_t i = 0; i < n; ++i) {
    q[i] = Eigen::Quaterniond(initial_T_W_C[i].linear()).normalized();
    t[i] = initial_T_W_C[i].translation();
  }

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::EigenQuaternionManifold quaternion_manifold;
  std::unique_ptr<ceres::HuberLoss> loop_loss;
  if (config.loop_huber > 0) loop_loss = std::make_unique<ceres::HuberLoss>(config.loop_huber);
  for (const PoseGraphEdge& e : edges) {
    auto* cost = new ceres::AutoDiffCostFunction<RelativePoseError, 6, 4, 3, 4, 3>(new RelativePoseError{
        e.T_from_to.translation(), Eigen::Quaterniond(e.T_from_to.linear()).normalized().conjugate(),
        1.0 / e.sigma_translation_m, 1.0 / e.sigma_rotation_rad});
    problem.AddResidualBlock(cost, e.loop ? loop_loss.get() : nullptr, q[e.from].coeffs().data(), t[e.from].data(),
                             q[e.to].coeffs().data(), t[e.to].data());
    problem.SetManifold(q[e.from].coeffs().data(), &quaternion_manifold);
    problem.SetManifold(q[e.to].coeffs().data(), &quaternion_manifold);
  }
  if (problem.HasParameterBlock(t[0].data())) {
    problem.SetParameterBlockConstant(q[0].coeffs().data());
    problem.SetParameterBlockConstant(t[0].data());
  }

  ceres::Solver::Options options;
  // Sparse Cholesky of the normal equations when Ceres has a sparse library;
  // otherwise conjugate gradients, which need none.
  options.linear_solver_type =
      ceres::IsSparseLinearAlgebraLibraryTypeAvailable(options.sparse_linear_algebra_library_type)
          ? ceres::SPARSE_NORMAL_CHOLESKY
          : ceres::CGNR;
  options.max_num_iterations = config.max_iterations;
  options.function_tolerance = config.function_tolerance;
  options.num_threads = config.threads;
  options.minimizer_progress_to_stdout = false;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  for (size_t i = 1; i < n; ++i) {
    if (!problem.HasParameterBlock(t[i].data())) continue;
    result.T_W_C[i].linear() = q[i].normalized().toRotationMatrix();
    result.T_W_C[i].translation() = t[i];
  }
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  return result;
}

}  // namespace semap
