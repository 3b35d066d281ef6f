#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "semap/base/error.hpp"
#include "semap/eval/trajectory_eval.hpp"

namespace semap {
namespace {

Eigen::Isometry3d Pose(double tx, double ty, double tz, double yaw_rad) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(tx, ty, tz);
  return T;
}

// A 3D curve sampled at 30 Hz for 4 s: not collinear, so alignment is unique.
Trajectory Curve() {
  Trajectory traj;
  for (int i = 0; i < 120; ++i) {
    const double t = i / 30.0;
    StampedPose p;
    p.timestamp = 100.0 + t;
    p.T_W_C = Pose(std::cos(t), std::sin(t), 0.2 * t, 0.3 * t);
    traj.push_back(p);
  }
  return traj;
}

TEST(TrajectoryEval, IdenticalTrajectoriesGiveZero) {
  const Trajectory gt = Curve();
  const TrajectoryEvaluation r = EvaluateTrajectory(gt, gt);
  EXPECT_EQ(r.associated, 120);
  EXPECT_NEAR(r.ate.rmse_m, 0.0, 1e-9);
  EXPECT_NEAR(r.ate.max_m, 0.0, 1e-9);
  EXPECT_GT(r.rpe.pairs, 80);
  EXPECT_NEAR(r.rpe.trans_rmse_m_per_s, 0.0, 1e-9);
  EXPECT_NEAR(r.rpe.rot_rmse_deg_per_s, 0.0, 1e-6);
}

TEST(TrajectoryEval, AlignmentRemovesGlobalRigidTransform) {
  const Trajectory gt = Curve();
  const Eigen::Isometry3d G = Pose(3.0, -2.0, 1.0, 1.2) *
                              Eigen::Isometry3d(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()));
  Trajectory est = gt;
  for (auto& p : est) p.T_W_C = G * p.T_W_C;
  const TrajectoryEvaluation r = EvaluateTrajectory(est, gt);
  EXPECT_NEAR(r.ate.rmse_m, 0.0, 1e-9);
  // The alignment found is the inverse of G.
  EXPECT_TRUE((r.ate.T_gt_est * G).isApprox(Eigen::Isometry3d::Identity(), 1e-9));
  // RPE is invariant to a global transform.
  EXPECT_NEAR(r.rpe.trans_rmse_m_per_s, 0.0, 1e-9);
}

TEST(TrajectoryEval, KnownOffsetOnHalfThePosesGivesKnownAte) {
  // Poses on a circle; every other estimate is pushed 2 cm along z (the
  // circle's axis). The best rigid alignment shifts everything by 1 cm, so
  // every error is exactly 1 cm.
  Trajectory gt, est;
  for (int i = 0; i < 60; ++i) {
    const double a = 2 * M_PI * i / 60.0;
    StampedPose p;
    p.timestamp = i * 0.1;
    p.T_W_C = Pose(std::cos(a), std::sin(a), 0.0, 0.0);
    gt.push_back(p);
    if (i % 2) p.T_W_C.translation().z() += 0.02;
    est.push_back(p);
  }
  const TrajectoryEvaluation r = EvaluateTrajectory(est, gt);
  EXPECT_NEAR(r.ate.rmse_m, 0.01, 1e-9);
  EXPECT_NEAR(r.ate.mean_m, 0.01, 1e-9);
  EXPECT_NEAR(r.ate.median_m, 0.01, 1e-9);
  EXPECT_NEAR(r.ate.max_m, 0.01, 1e-9);
}

TEST(TrajectoryEval, RpeOfKnownDrift) {
  // Ground truth moves 1 m/s along x, the estimate 1.1 m/s: RPE 0.1 m/s.
  Trajectory gt, est;
  for (int i = 0; i <= 50; ++i) {
    const double t = i * 0.1;
    gt.push_back({t, Pose(t, 0, 0, 0)});
    est.push_back({t, Pose(1.1 * t, 0, 0, 0)});
  }
  TrajectoryEvaluation r = EvaluateTrajectory(est, gt);
  EXPECT_EQ(r.rpe.pairs, 41);  // i = 0..40 have a j = i + 10
  EXPECT_NEAR(r.rpe.trans_rmse_m_per_s, 0.1, 1e-9);
  EXPECT_NEAR(r.rpe.rot_rmse_deg_per_s, 0.0, 1e-9);

  // Pure rotation drift: 2 deg/s about z, no translation.
  for (size_t i = 0; i < est.size(); ++i) {
    gt[i].T_W_C = Pose(0, 0, 0, 0);
    est[i].T_W_C = Pose(0, 0, 0, 2.0 * M_PI / 180.0 * est[i].timestamp);
  }
  r = EvaluateTrajectory(est, gt);
  EXPECT_NEAR(r.rpe.rot_rmse_deg_per_s, 2.0, 1e-9);
  EXPECT_NEAR(r.rpe.trans_rmse_m_per_s, 0.0, 1e-9);
}

TEST(TrajectoryEval, AssociatesWithinMaxDtOnly) {
  Trajectory gt = Curve();
  Trajectory est;
  // Estimates shifted by 5 ms associate at 0.02 s, not at 0.001 s.
  for (const auto& p : gt) est.push_back({p.timestamp + 0.005, p.T_W_C});
  EXPECT_EQ(AssociatePoses(est, gt, 0.02).size(), gt.size());
  EXPECT_TRUE(AssociatePoses(est, gt, 0.001).empty());
  EXPECT_THROW(EvaluateTrajectory(est, gt, {0.001, 1.0}), Error);
  EXPECT_THROW(EvaluateTrajectory({}, gt), Error);
  EXPECT_THROW(Validate(TrajectoryEvalConfig{-1.0, 1.0}), UsageError);
  EXPECT_THROW(Validate(TrajectoryEvalConfig{0.02, 0.0}), UsageError);
}

TEST(TrajectoryEval, CommandWritesJson) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "semap_test_eval_traj";
  fs::create_directories(dir);
  const auto write = [](const fs::path& path, const Trajectory& traj, double dz) {
    std::ofstream out(path);
    for (const auto& p : traj) {
      const Eigen::Quaterniond q(p.T_W_C.rotation());
      const Eigen::Vector3d t = p.T_W_C.translation();
      out << std::setprecision(12) << p.timestamp << " " << t.x() << " " << t.y() << " " << t.z() + dz
          << " " << q.x() << " " << q.y() << " " << q.z() << " " << q.w() << "\n";
    }
  };
  write(dir / "gt.txt", Curve(), 0.0);
  write(dir / "est.txt", Curve(), 0.5);  // a constant offset: removed by the alignment
  const std::string json = (dir / "ate.json").string();
  fs::remove(json);
  const std::string cmd = std::string(SEMAP_BINARY) + " eval trajectory --est " + (dir / "est.txt").string() +
                          " --gt " + (dir / "gt.txt").string() + " --json " + json + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["associated"].get<int>(), 120);
  EXPECT_NEAR(j["ate"]["rmse_m"].get<double>(), 0.0, 1e-6);
  // A missing file is a runtime error (1), a missing flag a usage error (2).
  EXPECT_EQ(WEXITSTATUS(std::system((std::string(SEMAP_BINARY) + " eval trajectory --est /nonexistent --gt " +
                                     (dir / "gt.txt").string() + " 2>/dev/null").c_str())), 1);
  EXPECT_EQ(WEXITSTATUS(std::system((std::string(SEMAP_BINARY) + " eval trajectory --gt x 2>/dev/null").c_str())), 2);
}

}  // namespace
}  // namespace semap
