// Maps in the ground truth's frame: --initial-pose puts an ICP map's first
// camera where the ground truth has it, and eval semantic --align auto moves
// a map made in another frame by the rigid alignment of its poses to the
// ground truth, so a map moved by a known transform scores as the unmoved one.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <pcl/point_types.h>

#include "semap/base/error.hpp"
#include "semap/eval/map_alignment.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/io/trajectory.hpp"
#include "semap/mapping/pipeline.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

/// A known rigid motion: 30 degrees about a tilted axis and 1.5 m away.
Eigen::Isometry3d KnownMotion() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d(0.2, 1.0, 0.3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1.5, -0.4, 0.7);
  return T;
}

Trajectory Moved(const Trajectory& trajectory, const Eigen::Isometry3d& T) {
  Trajectory out = trajectory;
  for (StampedPose& p : out) p.T_W_C = T * p.T_W_C;
  return out;
}

Trajectory ACurve() {
  Trajectory t;
  for (int i = 0; i < 20; ++i) {
    StampedPose p;
    p.timestamp = i * 0.1;
    p.T_W_C.linear() = Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
    p.T_W_C.translation() = Eigen::Vector3d(0.1 * i, 0.02 * i * i * 0.1, std::sin(0.3 * i));
    t.push_back(p);
  }
  return t;
}

TEST(MapAlignment, RecoversAKnownMotionAndLeavesAnAlignedMapAlone) {
  const Trajectory gt = ACurve();
  const Eigen::Isometry3d T = KnownMotion();
  const MapAlignment moved = AlignMapToGroundtruth(Moved(gt, T), gt, AlignMode::kAuto, 0.03, 0.02);
  ASSERT_TRUE(moved.applied) << moved.reason;
  EXPECT_EQ(moved.associated, 20);
  EXPECT_LT((moved.T_gt_map.matrix() - T.inverse().matrix()).norm(), 1e-9);
  EXPECT_LT(moved.ate_rmse_m, 1e-9);

  const MapAlignment same = AlignMapToGroundtruth(gt, gt, AlignMode::kAuto, 0.03, 0.02);
  EXPECT_FALSE(same.applied);
  EXPECT_TRUE(same.T_gt_map.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_FALSE(AlignMapToGroundtruth(Moved(gt, T), gt, AlignMode::kNone, 0.03, 0.02).applied);
  EXPECT_THROW(ParseAlignMode("always"), UsageError);
}

TEST(MapAlignment, PoseTextIsSevenNumbersWithAUnitQuaternion) {
  const Eigen::Isometry3d T = ParsePoseText("1 2 3 0 0 0.7071068 0.7071068");
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((T.rotation() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-6));
  for (const char* bad : {"1 2 3", "1 2 3 0 0 0 2", "1 2 3 0 0 0 1 5", "a b c d e f g", "1 2 3 0 0 0 nan",
                          "1e5 0 0 0 0 0 1"}) {
    EXPECT_THROW(ParsePoseText(bad), UsageError) << bad;
  }
}

double MeanIou(const std::string& json_path) {
  return nlohmann::json::parse(test::ReadText(json_path))["mean_iou"].get<double>();
}

TEST(MapAlignment, EvalAlignsAMapMovedByAKnownTransformToTheSameScore) {
  test::TempDir dir("map_alignment_eval");
  const std::string seq = dir / "seq", map = dir / "map", moved = dir / "moved";
  std::string err;
  ASSERT_EQ(test::RunSemap("synth " + seq + " --frames 21 --size 160x120 -q", nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --poses groundtruth --method posts --out " + map + " -q", nullptr, &err), 0)
      << err;
  ASSERT_EQ(test::RunSemap("eval semantic --pred " + map + " --gt " + seq + " --json " + (dir / "a.json"), nullptr,
                           &err), 0) << err;
  const double unmoved = MeanIou(dir / "a.json");
  EXPECT_GT(unmoved, 0.2);
  EXPECT_FALSE(nlohmann::json::parse(test::ReadText(dir / "a.json"))["alignment"]["applied"].get<bool>());

  // The same map in another frame: every point and pose moved by T.
  const Eigen::Isometry3d T = KnownMotion();
  std::filesystem::create_directories(moved);
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  LoadCloud(map + "/map.pcd", cloud);
  const Eigen::Isometry3f T_f = T.cast<float>();
  for (auto& p : cloud) p.getVector3fMap() = T_f * p.getVector3fMap();
  SavePcd(moved + "/map.pcd", cloud);
  test::WriteText(moved + "/classes.txt", test::ReadText(map + "/classes.txt"));
  WriteTumTrajectory(moved + "/poses.txt", Moved(ReadTumTrajectory(map + "/poses.txt"), T));

  ASSERT_EQ(test::RunSemap("eval semantic --pred " + moved + " --gt " + seq + " --json " + (dir / "b.json"), nullptr,
                           &err), 0) << err;
  const auto b = nlohmann::json::parse(test::ReadText(dir / "b.json"));
  ASSERT_TRUE(b["alignment"]["applied"].get<bool>());
  EXPECT_NEAR(b["mean_iou"].get<double>(), unmoved, 0.005);
  ASSERT_EQ(test::RunSemap("eval semantic --pred " + moved + " --gt " + seq + " --align none --json " +
                               (dir / "c.json"), nullptr, &err), 0) << err;
  EXPECT_LT(MeanIou(dir / "c.json"), 0.5 * unmoved);
}

TEST(MapAlignment, InitialPoseGroundtruthPutsTheFirstIcpPoseOnTheGroundTruth) {
  test::TempDir dir("initial_pose");
  const std::string seq = dir / "seq", out = dir / "out";
  std::string err;
  ASSERT_EQ(test::RunSemap("synth " + seq + " --trajectory walk --frames 12 --size 160x120 -q", nullptr, &err), 0)
      << err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --initial-pose groundtruth --out " + out + " -q", nullptr, &err), 0) << err;
  const Trajectory poses = ReadTumTrajectory(out + "/poses.txt");
  const Trajectory gt = ReadTumTrajectory(seq + "/groundtruth.txt");
  ASSERT_FALSE(poses.empty());
  const auto first = InterpolatePose(gt, poses.front().timestamp, 0.02);
  ASSERT_TRUE(first);
  EXPECT_LT((poses.front().T_W_C.matrix() - first->matrix()).norm(), 1e-5);

  EXPECT_EQ(test::RunSemap("map " + seq + " --initial-pose '1 2 3' --out " + (dir / "bad") + " -q", nullptr, &err), 2);
  EXPECT_NE(err.find("--initial-pose"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
}

}  // namespace
}  // namespace semap
