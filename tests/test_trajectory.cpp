#include <gtest/gtest.h>

#include <cmath>

#include "semap/base/error.hpp"
#include "semap/io/trajectory.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

StampedPose Pose(double t, const Eigen::Vector3d& xyz, double yaw_rad) {
  StampedPose p;
  p.timestamp = t;
  p.T_W_C.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.T_W_C.translation() = xyz;
  return p;
}

TEST(InterpolatePose, LinearAndSlerp) {
  const Trajectory traj = {Pose(1.0, {0, 0, 0}, 0.0), Pose(2.0, {2, 4, 0}, M_PI / 2)};
  const auto mid = InterpolatePose(traj, 1.25);
  ASSERT_TRUE(mid.has_value());
  EXPECT_TRUE(mid->translation().isApprox(Eigen::Vector3d(0.5, 1.0, 0.0), 1e-12));
  const Eigen::AngleAxisd aa(mid->rotation());
  EXPECT_NEAR(aa.angle(), M_PI / 8, 1e-12);  // a quarter of 90 degrees
  EXPECT_TRUE(InterpolatePose(traj, 2.0)->isApprox(traj[1].T_W_C));
}

TEST(InterpolatePose, OutsideTrajectory) {
  const Trajectory traj = {Pose(1.0, {0, 0, 0}, 0.0), Pose(2.0, {1, 0, 0}, 0.0)};
  EXPECT_FALSE(InterpolatePose(traj, 0.5).has_value());
  EXPECT_FALSE(InterpolatePose(traj, 2.5).has_value());
  EXPECT_TRUE(InterpolatePose(traj, 0.99).has_value());  // within 0.02 s of the first pose
  EXPECT_FALSE(InterpolatePose({}, 1.0).has_value());
}

TEST(TumTrajectory, RoundTripAndErrors) {
  test::TempDir dir("traj");
  const Trajectory traj = {Pose(1.5, {0.1, -0.2, 0.3}, 0.3), Pose(1.6, {0.2, -0.2, 0.3}, 0.4)};
  WriteTumTrajectory(dir / "t.txt", traj);
  const Trajectory back = ReadTumTrajectory(dir / "t.txt");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_DOUBLE_EQ(back[1].timestamp, 1.6);
  EXPECT_TRUE(back[0].T_W_C.isApprox(traj[0].T_W_C, 1e-7));
  test::WriteText(dir / "bad.txt", "# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0\n");
  try {
    ReadTumTrajectory(dir / "bad.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
  }
  test::WriteText(dir / "zero.txt", "1 0 0 0 0 0 0 0\n");
  EXPECT_THROW(ReadTumTrajectory(dir / "zero.txt"), InputError);
  test::WriteText(dir / "nan.txt", "1 nan 0 0 0 0 0 1\n");
  EXPECT_THROW(ReadTumTrajectory(dir / "nan.txt"), InputError);
}

}  // namespace
}  // namespace semap

TEST(TumTrajectory, CamerasAreUprightAlongTheirMeanUp) {
  // A camera looking along +x with its up (-y) along +z, as semap synth
  // holds it, turning about z; and the same cameras in their first one's
  // axes (+y down), as some recordings' ground truth has them.
  Eigen::Matrix3d level;
  level.col(0) = Eigen::Vector3d(0, -1, 0);  // right
  level.col(1) = Eigen::Vector3d(0, 0, -1);  // down
  level.col(2) = Eigen::Vector3d(1, 0, 0);   // forward
  semap::Trajectory turning, first_camera;
  for (int i = 0; i < 8; ++i) {
    semap::StampedPose p;
    p.T_W_C.linear() = Eigen::AngleAxisd(i * M_PI / 4, Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) * level;  // tilted 17 degrees
    turning.push_back(p);
    p.T_W_C.linear() = level.transpose() * p.T_W_C.linear();
    first_camera.push_back(p);
  }
  EXPECT_TRUE(semap::CamerasUpright(turning, Eigen::Vector3d::UnitZ()));
  EXPECT_FALSE(semap::CamerasUpright(turning, -Eigen::Vector3d::UnitY()));
  EXPECT_FALSE(semap::CamerasUpright(first_camera, Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(semap::CamerasUpright(first_camera, -Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(semap::CamerasUpright({}, Eigen::Vector3d::UnitZ()));
}
