#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "semap/base/error.hpp"
#include "semap/io/rgbd.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

Intrinsics Small() { return Intrinsics{100.0, 200.0, 1.5, 1.0, 4, 3, 1000.0}; }

TEST(BackProject, HandComputedPixels) {
  cv::Mat depth(3, 4, CV_16UC1, cv::Scalar(0));
  depth.at<uint16_t>(0, 0) = 2000;  // u=0 v=0, 2 m
  depth.at<uint16_t>(2, 3) = 500;   // u=3 v=2, 0.5 m
  cv::Mat color(3, 4, CV_8UC3, cv::Scalar(10, 20, 30));
  ColorCloud cloud;
  BackProject(depth, color, Small(), BackProjectConfig{}, cloud);
  ASSERT_EQ(cloud.size(), 2u);
  // x = (u - cx) z / fx, y = (v - cy) z / fy
  EXPECT_FLOAT_EQ(cloud[0].z, 2.0f);
  EXPECT_FLOAT_EQ(cloud[0].x, (0 - 1.5f) * 2.0f / 100.0f);
  EXPECT_FLOAT_EQ(cloud[0].y, (0 - 1.0f) * 2.0f / 200.0f);
  EXPECT_FLOAT_EQ(cloud[1].x, (3 - 1.5f) * 0.5f / 100.0f);
  EXPECT_FLOAT_EQ(cloud[1].y, (2 - 1.0f) * 0.5f / 200.0f);
  EXPECT_EQ(cloud[0].r, 30);  // BGR -> r
  EXPECT_EQ(cloud[0].b, 10);
}

TEST(BackProject, DepthRangeAndStride) {
  cv::Mat depth(3, 4, CV_16UC1, cv::Scalar(1000));
  depth.at<uint16_t>(1, 1) = 9000;  // 9 m: beyond max
  depth.at<uint16_t>(0, 1) = 50;    // 5 cm: below min
  ColorCloud cloud;
  BackProject(depth, cv::Mat(), Small(), BackProjectConfig{}, cloud);
  EXPECT_EQ(cloud.size(), 10u);
  BackProjectConfig strided;
  strided.stride = 2;  // pixels (0,0) (2,0) (0,2) (2,2)
  BackProject(depth, cv::Mat(), Small(), strided, cloud);
  EXPECT_EQ(cloud.size(), 4u);
  BackProjectConfig bad;
  bad.max_depth_m = 0.05;
  EXPECT_THROW(Validate(bad), UsageError);
}

TEST(BackProject, ToWorldEqualsCameraCloudTransformedAndBoxesBoth) {
  cv::Mat depth(3, 4, CV_16UC1, cv::Scalar(0));
  depth.at<uint16_t>(0, 0) = 2000;
  depth.at<uint16_t>(2, 3) = 500;
  depth.at<uint16_t>(1, 2) = 1000;
  Eigen::Isometry3f T_W_C = Eigen::Isometry3f::Identity();
  T_W_C.linear() = Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()).toRotationMatrix();
  T_W_C.translation() = Eigen::Vector3f(0.5f, -1.0f, 2.0f);
  ColorCloud points_C;
  BackProject(depth, cv::Mat(), Small(), BackProjectConfig{}, points_C);
  WorldCloud world;
  BackProjectToWorld(depth, cv::Mat(), Small(), BackProjectConfig{}, T_W_C, world);
  ASSERT_EQ(world.points_W.size(), 3u);
  Eigen::AlignedBox3f box_C, box_W;
  for (size_t i = 0; i < 3; ++i) {
    // The same floats as Eigen's R * p_C + t, to the bit.
    const Eigen::Vector3f p_W = T_W_C.linear() * points_C[i].getVector3fMap() + T_W_C.translation();
    EXPECT_EQ(world.points_W[i].x, p_W.x());
    EXPECT_EQ(world.points_W[i].y, p_W.y());
    EXPECT_EQ(world.points_W[i].z, p_W.z());
    EXPECT_EQ(world.points_W[i].data[3], 1.0f);  // PCL's homogeneous padding
    EXPECT_EQ(world.points_W[i].rgba, 0xFFFFFFFFu);  // no color image: white, opaque
    box_C.extend(points_C[i].getVector3fMap());
    box_W.extend(p_W);
  }
  EXPECT_TRUE(world.bounds_C.isApprox(box_C, 1e-6f));
  EXPECT_TRUE(world.bounds_W.isApprox(box_W, 1e-5f));
  EXPECT_FLOAT_EQ(world.bounds_C.min().z(), 0.5f);
  EXPECT_FLOAT_EQ(world.bounds_C.max().z(), 2.0f);
  BackProjectToWorld(cv::Mat(), cv::Mat(), Small(), BackProjectConfig{}, T_W_C, world);
  EXPECT_TRUE(world.points_W.empty());
  EXPECT_TRUE(world.bounds_W.isEmpty());
}

TEST(BackProject, ToWorldGivesEigensFloatsToTheBit) {
  // Many pixels and depths: a different order of the sums changes some bits.
  const Intrinsics k{525.0, 525.0, 319.5, 239.5, 64, 48, 5000.0};
  cv::Mat depth(48, 64, CV_16UC1);
  cv::Mat color(48, 64, CV_8UC3);
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      depth.at<uint16_t>(v, u) = static_cast<uint16_t>(2000 + (u * 7919 + v * 104729) % 20000);
      color.at<cv::Vec3b>(v, u) = cv::Vec3b(u, v, u + v);
    }
  }
  Eigen::Isometry3f T_W_C = Eigen::Isometry3f::Identity();
  T_W_C.linear() = Eigen::AngleAxisf(2.1f, Eigen::Vector3f(-3, 1, 2).normalized()).toRotationMatrix();
  T_W_C.translation() = Eigen::Vector3f(1.3f, 0.7f, -2.9f);
  ColorCloud points_C;
  BackProject(depth, color, k, BackProjectConfig{}, points_C);
  WorldCloud world;
  BackProjectToWorld(depth, color, k, BackProjectConfig{}, T_W_C, world);
  ASSERT_EQ(points_C.size(), 64u * 48u);
  ASSERT_EQ(world.points_W.size(), points_C.size());
  for (size_t i = 0; i < points_C.size(); ++i) {
    const Eigen::Vector3f p_W = T_W_C.linear() * points_C[i].getVector3fMap() + T_W_C.translation();
    ASSERT_EQ(world.points_W[i].getVector3fMap(), p_W) << "point " << i;
    ASSERT_EQ(world.points_W[i].rgba, points_C[i].rgba) << "point " << i;
  }
  const int u = 10, v = 20;  // the point of pixel (u, v), by hand
  const pcl::PointXYZRGB& p = points_C[static_cast<size_t>(v * 64 + u)];
  const float z = depth.at<uint16_t>(v, u) / 5000.0f;
  EXPECT_FLOAT_EQ(p.z, z);
  EXPECT_FLOAT_EQ(p.x, (u - 319.5f) * z / 525.0f);
  EXPECT_EQ(p.b, u);
  EXPECT_EQ(p.r, u + v);
}

TEST(BackProject, EmptyDepth) {
  ColorCloud cloud;
  BackProject(cv::Mat(), cv::Mat(), Small(), BackProjectConfig{}, cloud);
  EXPECT_TRUE(cloud.empty());
}

TEST(LoadRgbd, RejectsBadImages) {
  test::TempDir dir("rgbd");
  const Intrinsics k = Small();
  cv::imwrite(dir / "c.png", cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::imwrite(dir / "d16.png", cv::Mat(3, 4, CV_16UC1, cv::Scalar(1000)));
  cv::imwrite(dir / "d8.png", cv::Mat(3, 4, CV_8UC1, cv::Scalar(10)));
  cv::imwrite(dir / "dbig.png", cv::Mat(6, 8, CV_16UC1, cv::Scalar(10)));
  test::WriteText(dir / "corrupt.png", "not a png");
  FrameEntry ok{0, 0, dir / "c.png", dir / "d16.png"};
  EXPECT_EQ(LoadRgbd(ok, k).depth.type(), CV_16UC1);
  auto expect_error = [&](FrameEntry e, const std::string& file, const std::string& words) {
    try {
      LoadRgbd(e, k);
      ADD_FAILURE() << "no error for " << file;
    } catch (const InputError& error) {
      EXPECT_EQ(error.path(), file);
      EXPECT_NE(std::string(error.what()).find(words), std::string::npos) << error.what();
    }
  };
  expect_error({0, 0, dir / "c.png", dir / "d8.png"}, dir / "d8.png", "8-bit");
  expect_error({0, 0, dir / "c.png", dir / "dbig.png"}, dir / "dbig.png", "8x6");
  expect_error({0, 0, dir / "c.png", dir / "corrupt.png"}, dir / "corrupt.png", "cannot decode");
  expect_error({0, 0, dir / "c.png", dir / "missing.png"}, dir / "missing.png", "missing");
  expect_error({0, 0, dir / "corrupt.png", dir / "d16.png"}, dir / "corrupt.png", "cannot decode");
}

}  // namespace
}  // namespace semap
