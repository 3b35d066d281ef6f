// Pose-graph optimisation: hand-made loops whose least-squares answer is known
// in closed form (translation and rotation inconsistencies spread over the
// cycle), a noisy two-lap circle against its ground truth, the robust loss on
// an outlier loop, and the input checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "semap/base/error.hpp"
#include "semap/registration/pose_graph.hpp"

namespace semap {
namespace {

Eigen::Isometry3d Pose(double yaw_rad, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = t;
  return T;
}

PoseGraphEdge Edge(int from, int to, const Eigen::Isometry3d& T_from_to, double sigma_t = 0.01,
                   double sigma_r = 0.01, bool loop = false) {
  PoseGraphEdge e;
  e.from = from, e.to = to, e.T_from_to = T_from_to;
  e.sigma_translation_m = sigma_t, e.sigma_rotation_rad = sigma_r, e.loop = loop;
  return e;
}

// Poses chained from T_W_0 along edges 0 -> 1, 1 -> 2, ... (the odometry).
std::vector<Eigen::Isometry3d> Chain(const Eigen::Isometry3d& T_W_0, const std::vector<PoseGraphEdge>& odometry) {
  std::vector<Eigen::Isometry3d> T_W_C = {T_W_0};
  for (const PoseGraphEdge& e : odometry) T_W_C.push_back(T_W_C.back() * e.T_from_to);
  return T_W_C;
}

Eigen::Isometry3d Relative(const std::vector<Eigen::Isometry3d>& T_W_C, const PoseGraphEdge& e) {
  return T_W_C[e.from].inverse() * T_W_C[e.to];
}

double RotationDistanceRad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::Quaterniond(a.linear()).angularDistance(Eigen::Quaterniond(b.linear()));
}

// The largest distance a pose moved [m].
double MaxShiftM(const std::vector<Eigen::Isometry3d>& a, const std::vector<Eigen::Isometry3d>& b) {
  double shift = 0;
  for (size_t i = 0; i < a.size(); ++i) shift = std::max(shift, (a[i].translation() - b[i].translation()).norm());
  return shift;
}

// A pose 0 away from the world origin: the closed forms are relative and must not depend on it.
Eigen::Isometry3d SomeT_W_0() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.2, 1.0).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(2.0, -1.0, 0.5);
  return T;
}

PoseGraphConfig Quadratic() {
  PoseGraphConfig config;
  config.loop_huber = 0;
  return config;
}

TEST(PoseGraph, SquareLoopSpreadsATranslationInconsistencyEquallyOverItsEdges) {
  // A square: 4 edges of 1 m along x then a 90 deg left turn; the loop edge
  // 3 -> 0 measures its translation off by e (in pose 3's frame), rotations
  // consistent. With the rotations fixed the problem is linear: the world-
  // frame residuals w_k = R_k r_k of the 4 edges (R_k: rotation of edge k's
  // `from`, r_k = R_k^T (t_to - t_from) - t_k) sum around the cycle to minus
  // the closure error c = sum_k R_k t_k = R_3 e, so the least-squares answer
  // with equal sigmas is w_k = -c / 4: each edge's optimized translation is
  // t_k - R_k^T R_3 e / 4, i.e. x - R_k^T R_3 e / 4 for odometry and
  // x + e - e / 4 for the loop edge. Rotations are made stiff (sigma_r << sigma_t):
  // a translation residual r_k also has a torque t_k x r_k on R_k, which
  // tilts them by O(sigma_r^2 / sigma_t^2) = 1e-8 of it.
  const double sigma_t = 0.1, sigma_r = 1e-5;
  const Eigen::Isometry3d side = Pose(M_PI / 2, Eigen::Vector3d::UnitX());
  std::vector<PoseGraphEdge> edges;
  for (int k = 0; k < 3; ++k) edges.push_back(Edge(k, k + 1, side, sigma_t, sigma_r));
  const std::vector<Eigen::Isometry3d> initial = Chain(SomeT_W_0(), edges);
  const Eigen::Vector3d e(0.08, -0.04, 0.02);
  edges.push_back(Edge(3, 0, Pose(M_PI / 2, Eigen::Vector3d::UnitX() + e), sigma_t, sigma_r, true));

  const PoseGraphResult result = OptimizePoseGraph(initial, edges, Quadratic());
  ASSERT_EQ(result.T_W_C.size(), 4u);
  EXPECT_TRUE(result.converged);
  EXPECT_TRUE(result.T_W_C[0].matrix() == initial[0].matrix());  // pose 0 fixed, bit for bit
  const Eigen::Matrix3d R_3 = Eigen::AngleAxisd(3 * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int k = 0; k < 4; ++k) {
    const Eigen::Matrix3d R_k = Eigen::AngleAxisd(k * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d expected = edges[k].T_from_to.translation() - R_k.transpose() * R_3 * e / 4;
    const Eigen::Isometry3d T_from_to = Relative(result.T_W_C, edges[k]);
    EXPECT_LT((T_from_to.translation() - expected).norm(), 1e-6) << "edge " << k;
    EXPECT_LT(RotationDistanceRad(T_from_to, side), 1e-6) << "edge " << k;
  }
  // The cost: 4 residuals of |e| / 4 / sigma_t, halved.
  EXPECT_NEAR(result.initial_cost, 0.5 * e.squaredNorm() / (sigma_t * sigma_t), 1e-9);
  EXPECT_NEAR(result.final_cost, 0.5 * 4 * (e / 4).squaredNorm() / (sigma_t * sigma_t), 1e-6);
}

TEST(PoseGraph, StraightCycleSharesTheErrorInProportionToTheVariances) {
  // Poses 1 m apart along x, the loop edge 3 -> 0 measuring -3 m + e. All
  // translations and residuals lie along x, so the torques t_k x r_k vanish
  // and the answer is exact for any rotation sigma: minimising
  // sum w_k^2 / sigma_k^2 subject to sum w_k = -e gives w_k = -e sigma_k^2 / sum sigma^2.
  // sigma 1 cm on the 3 odometry edges and 2 cm on the loop: sum sigma^2 =
  // 7e-4 m^2, so each odometry edge takes e/7 and the loop edge 4e/7.
  const double e = 0.06;
  std::vector<PoseGraphEdge> edges;
  for (int k = 0; k < 3; ++k) edges.push_back(Edge(k, k + 1, Pose(0, Eigen::Vector3d::UnitX())));
  const std::vector<Eigen::Isometry3d> initial = Chain(SomeT_W_0(), edges);
  edges.push_back(Edge(3, 0, Pose(0, Eigen::Vector3d(-3 + e, 0, 0)), 0.02, 0.01, true));

  const PoseGraphResult result = OptimizePoseGraph(initial, edges, Quadratic());
  EXPECT_TRUE(result.converged);
  const double expected_x[] = {1 - e / 7, 1 - e / 7, 1 - e / 7, -3 + e - 4 * e / 7};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Isometry3d T_from_to = Relative(result.T_W_C, edges[k]);
    EXPECT_LT((T_from_to.translation() - Eigen::Vector3d(expected_x[k], 0, 0)).norm(), 1e-8) << "edge " << k;
    EXPECT_LT(RotationDistanceRad(T_from_to, Eigen::Isometry3d::Identity()), 1e-9) << "edge " << k;
  }
}

TEST(PoseGraph, SpinInPlaceSpreadsARotationInconsistencyEqually) {
  // A camera turning on the spot: 4 edges of +90 deg yaw, the loop edge 3 -> 0
  // measuring 90 deg + phi. Translations are all zero and stay so. All
  // rotations share the axis, so edge k's error angle is
  // d_k = yaw_to - yaw_from - yaw_k and its residual 2 sin(d_k / 2) / sigma_r;
  // the d_k sum to -phi around the cycle. Lagrange: 2 sin(d_k) / sigma_r^2 is
  // equal for all k, so with equal sigmas every d_k = -phi / 4 exactly (no
  // small-angle approximation): odometry edges turn 90 deg - phi/4, the loop
  // edge 90 deg + 3 phi / 4.
  const double phi = 0.04;
  std::vector<PoseGraphEdge> edges;
  for (int k = 0; k < 3; ++k) edges.push_back(Edge(k, k + 1, Pose(M_PI / 2, Eigen::Vector3d::Zero())));
  const std::vector<Eigen::Isometry3d> initial = Chain(Pose(0.3, Eigen::Vector3d(1, 2, 3)), edges);
  edges.push_back(Edge(3, 0, Pose(M_PI / 2 + phi, Eigen::Vector3d::Zero()), 0.01, 0.01, true));

  const PoseGraphResult result = OptimizePoseGraph(initial, edges, Quadratic());
  EXPECT_TRUE(result.converged);
  const double expected_yaw[] = {M_PI / 2 - phi / 4, M_PI / 2 - phi / 4, M_PI / 2 - phi / 4, M_PI / 2 + 3 * phi / 4};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Isometry3d T_from_to = Relative(result.T_W_C, edges[k]);
    EXPECT_LT(RotationDistanceRad(T_from_to, Pose(expected_yaw[k], Eigen::Vector3d::Zero())), 1e-8) << "edge " << k;
    EXPECT_LT(T_from_to.translation().norm(), 1e-12) << "edge " << k;
  }
  // Cost: 4 residuals of 2 sin(phi / 8) / sigma_r, halved.
  EXPECT_NEAR(result.final_cost, 0.5 * 4 * std::pow(2 * std::sin(phi / 8) / 0.01, 2), 1e-6);
}

TEST(PoseGraph, ConsistentLoopStaysUnchanged) {
  std::vector<PoseGraphEdge> edges;
  for (int k = 0; k < 3; ++k) edges.push_back(Edge(k, k + 1, Pose(M_PI / 2, Eigen::Vector3d(1, 0, 0.1))));
  const std::vector<Eigen::Isometry3d> initial = Chain(SomeT_W_0(), edges);
  edges.push_back(Edge(3, 0, initial[3].inverse() * initial[0], 0.01, 0.01, true));

  const PoseGraphResult result = OptimizePoseGraph(initial, edges);
  EXPECT_TRUE(result.converged);
  EXPECT_LT(result.initial_cost, 1e-20);
  EXPECT_LT(result.final_cost, 1e-20);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(result.T_W_C[i].isApprox(initial[i], 1e-9)) << "pose " << i;
}

// Perturbs T by a random motion of the given standard deviations in each axis.
Eigen::Isometry3d Noisy(const Eigen::Isometry3d& T, double sigma_t, double sigma_r, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d rotation(n(rng) * sigma_r, n(rng) * sigma_r, n(rng) * sigma_r);
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  delta.linear() = Eigen::AngleAxisd(rotation.norm(), rotation.normalized()).toRotationMatrix();
  delta.translation() = Eigen::Vector3d(n(rng), n(rng), n(rng)) * sigma_t;
  return T * delta;
}

double MeanTranslationErrorM(const std::vector<Eigen::Isometry3d>& a, const std::vector<Eigen::Isometry3d>& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += (a[i].translation() - b[i].translation()).norm();
  return sum / a.size();
}

TEST(PoseGraph, NoisyTwoLapCircleGetsCloserToTheGroundTruth) {
  // Two laps of 30 poses round a 2 m circle; odometry with 1 cm / 0.01 rad
  // noise drifts, loop edges from lap 2 to lap 1 every 5 poses pull it back.
  const int lap = 30;
  std::vector<Eigen::Isometry3d> truth;
  for (int i = 0; i < 2 * lap; ++i) {
    const double a = 2 * M_PI * i / lap;
    truth.push_back(Pose(a + M_PI / 2, Eigen::Vector3d(2 * std::cos(a), 2 * std::sin(a), 0.1 * std::sin(3 * a))));
  }
  std::mt19937 rng(7);
  std::vector<PoseGraphEdge> edges;
  for (int i = 0; i + 1 < 2 * lap; ++i) {
    edges.push_back(Edge(i, i + 1, Noisy(truth[i].inverse() * truth[i + 1], 0.01, 0.01, rng)));
  }
  const std::vector<Eigen::Isometry3d> odometry = Chain(truth[0], edges);
  for (int i = 0; i < lap; i += 5) {
    edges.push_back(Edge(i + lap, i, Noisy(truth[i + lap].inverse() * truth[i], 0.01, 0.01, rng), 0.01, 0.01, true));
  }

  const PoseGraphResult result = OptimizePoseGraph(odometry, edges);
  EXPECT_TRUE(result.converged);
  EXPECT_LT(result.final_cost, result.initial_cost);
  const double odometry_error_m = MeanTranslationErrorM(odometry, truth);
  const double optimized_error_m = MeanTranslationErrorM(result.T_W_C, truth);
  EXPECT_GT(odometry_error_m, 0.05);
  EXPECT_LT(optimized_error_m, 0.5 * odometry_error_m) << "odometry " << odometry_error_m << " m";
}

TEST(PoseGraph, HuberLossLimitsAGrossOutlierLoop) {
  // A consistent straight chain of 10 poses and one wrong loop edge claiming
  // pose 9 is 2 m off: 200 sigma. The quadratic loss bends the chain until
  // the loop's residual is ~16 sigma; the Huber loss (threshold 1 sigma)
  // caps the loop's pull at a 1-sigma residual's and bends it ~10x less.
  std::vector<PoseGraphEdge> edges;
  for (int k = 0; k < 9; ++k) edges.push_back(Edge(k, k + 1, Pose(0.05, Eigen::Vector3d(0.5, 0, 0))));
  const std::vector<Eigen::Isometry3d> initial = Chain(Eigen::Isometry3d::Identity(), edges);
  Eigen::Isometry3d wrong = initial[9].inverse() * initial[0];
  wrong.translation() += Eigen::Vector3d(0, 2, 0);
  edges.push_back(Edge(9, 0, wrong, 0.01, 0.01, true));

  const double quadratic_shift_m = MaxShiftM(OptimizePoseGraph(initial, edges, Quadratic()).T_W_C, initial);
  PoseGraphConfig robust;
  robust.loop_huber = 1.0;
  const PoseGraphResult result = OptimizePoseGraph(initial, edges, robust);
  EXPECT_TRUE(result.converged);
  const double robust_shift_m = MaxShiftM(result.T_W_C, initial);
  EXPECT_GT(quadratic_shift_m, 0.5);
  EXPECT_LT(robust_shift_m, 0.2 * quadratic_shift_m) << "quadratic " << quadratic_shift_m << " m";
}

TEST(PoseGraph, EmptyInputAndPosesNoEdgeTouches) {
  const PoseGraphResult empty = OptimizePoseGraph({}, {});
  EXPECT_TRUE(empty.T_W_C.empty());
  EXPECT_TRUE(empty.converged);

  const std::vector<Eigen::Isometry3d> poses = {SomeT_W_0(), Pose(1.0, Eigen::Vector3d(1, 2, 3)),
                                                Pose(-0.5, Eigen::Vector3d(0, 0, 1))};
  const PoseGraphResult no_edges = OptimizePoseGraph(poses, {});
  EXPECT_TRUE(no_edges.converged);
  EXPECT_EQ(no_edges.iterations, 0);
  ASSERT_EQ(no_edges.T_W_C.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(no_edges.T_W_C[i].matrix() == poses[i].matrix());

  // One edge 0 -> 2 moves pose 2 onto its measurement; pose 1, untouched, keeps its value bit for bit.
  const Eigen::Isometry3d T_0_2 = Pose(0.2, Eigen::Vector3d(0.3, 0, 0));
  const PoseGraphResult one_edge = OptimizePoseGraph(poses, {Edge(0, 2, T_0_2)});
  EXPECT_TRUE(one_edge.T_W_C[0].matrix() == poses[0].matrix());
  EXPECT_TRUE(one_edge.T_W_C[1].matrix() == poses[1].matrix());
  EXPECT_TRUE(one_edge.T_W_C[2].isApprox(poses[0] * T_0_2, 1e-6));
  EXPECT_LT(one_edge.final_cost, 1e-10);
}

TEST(PoseGraph, RejectsBadEdgesAndConfigs) {
  const std::vector<Eigen::Isometry3d> poses(3, Eigen::Isometry3d::Identity());
  const Eigen::Isometry3d T = Pose(0, Eigen::Vector3d(1, 0, 0));
  EXPECT_THROW(OptimizePoseGraph(poses, {Edge(0, 3, T)}), Error);
  EXPECT_THROW(OptimizePoseGraph(poses, {Edge(-1, 1, T)}), Error);
  EXPECT_THROW(OptimizePoseGraph({}, {Edge(0, 1, T)}), Error);
  EXPECT_THROW(OptimizePoseGraph(poses, {Edge(1, 1, T)}), Error);
  EXPECT_THROW(OptimizePoseGraph(poses, {Edge(0, 1, T, 0.0)}), Error);
  EXPECT_THROW(OptimizePoseGraph(poses, {Edge(0, 1, T, 0.01, -1.0)}), Error);
  EXPECT_THROW(OptimizePoseGraph(poses, {Edge(0, 1, T, std::nan(""))}), Error);
  EXPECT_THROW(OptimizePoseGraph(poses, {Edge(0, 1, T, 0.01, INFINITY)}), Error);
  Eigen::Isometry3d bad = T;
  bad.translation().x() = std::nan("");
  EXPECT_THROW(OptimizePoseGraph(poses, {Edge(0, 1, bad)}), Error);
  EXPECT_THROW(OptimizePoseGraph({T, bad}, {Edge(0, 1, T)}), Error);

  const auto field = [](void (*edit)(PoseGraphConfig&)) {
    PoseGraphConfig config;
    edit(config);
    try {
      Validate(config);
    } catch (const UsageError& e) {
      return e.field();
    }
    return std::string("(valid)");
  };
  EXPECT_EQ(field([](PoseGraphConfig&) {}), "(valid)");
  EXPECT_EQ(field([](PoseGraphConfig& c) { c.max_iterations = -1; }), "max_iterations");
  EXPECT_EQ(field([](PoseGraphConfig& c) { c.loop_huber = -1; }), "loop_huber");
  EXPECT_EQ(field([](PoseGraphConfig& c) { c.loop_huber = std::nan(""); }), "loop_huber");
  EXPECT_EQ(field([](PoseGraphConfig& c) { c.threads = 0; }), "threads");
  EXPECT_EQ(field([](PoseGraphConfig& c) { c.function_tolerance = -1e-3; }), "function_tolerance");
  PoseGraphConfig bad_config;
  bad_config.threads = 0;
  EXPECT_THROW(OptimizePoseGraph(poses, {}, bad_config), UsageError);
}

}  // namespace
}  // namespace semap
