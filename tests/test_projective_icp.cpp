#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "semap/registration/depth_filter.hpp"
#include "semap/registration/local_model.hpp"
#include "semap/registration/projective_icp.hpp"
#include "support/synthetic_scene.hpp"

namespace semap {
namespace {

using testing::CameraPose;
using testing::FurnishedRoom;
using testing::RenderDepth;

using testing::RotationErrorDeg;
using testing::TranslationError;

PointPyramid Pyramid(const cv::Mat& raw, const Intrinsics& k, bool filter) {
  cv::Mat half = HalveDepth(DepthToMetres(raw, k.depth_scale, 0.1, 8.0));
  if (filter) half = FilterDepth(half);
  return BuildPointPyramid(half, HalvedIntrinsics(k), 3);
}

TEST(DepthFilter, KeepsEdgesAndHolesAndSmoothsNoise) {
  // A step from 1 m to 2 m with a hole; noise only on the left half.
  cv::Mat depth(20, 20, CV_32FC1);
  for (int v = 0; v < 20; ++v) {
    for (int u = 0; u < 20; ++u) depth.at<float>(v, u) = u < 10 ? 1.0f + ((u + v) % 2 ? 0.004f : -0.004f) : 2.0f;
  }
  depth.at<float>(5, 15) = 0.0f;
  const cv::Mat out = FilterDepth(depth);
  EXPECT_EQ(out.at<float>(5, 15), 0.0f);                // holes stay holes
  EXPECT_FLOAT_EQ(out.at<float>(10, 11), 2.0f);         // no bleeding across the edge
  EXPECT_NEAR(out.at<float>(10, 5), 1.0f, 0.0015f);     // noise of 4 mm is smoothed
  EXPECT_TRUE(FilterDepth(cv::Mat()).empty());
  EXPECT_EQ(CountValidDepth(out), 399);
}

TEST(DepthFilter, HalvesAndConvertsWithRange) {
  cv::Mat raw(2, 4, CV_16UC1, cv::Scalar(0));
  raw.at<uint16_t>(0, 0) = 1000, raw.at<uint16_t>(0, 1) = 1010, raw.at<uint16_t>(1, 1) = 3000;  // 3 m: an edge
  raw.at<uint16_t>(0, 2) = 65535;  // beyond max depth
  const cv::Mat m = DepthToMetres(raw, 1000.0, 0.1, 8.0);
  EXPECT_FLOAT_EQ(m.at<float>(0, 1), 1.01f);
  EXPECT_EQ(m.at<float>(0, 2), 0.0f);
  const cv::Mat h = HalveDepth(m);
  ASSERT_EQ(h.cols, 2);
  // Harmonic mean of 1.0 and 1.01 m; the 3 m pixel is not averaged in.
  EXPECT_NEAR(h.at<float>(0, 0), 2.0 / (1.0 / 1.0 + 1.0 / 1.01), 1e-6);
  EXPECT_EQ(h.at<float>(0, 1), 0.0f);
}

TEST(ProjectiveIcp, RecoversKnownMotionBetweenTwoSyntheticFrames) {
  const Intrinsics k;  // 640x480, fx = 525
  const auto scene = FurnishedRoom();
  const Eigen::Isometry3d T_W_A = CameraPose({0.0, 0.0, -0.5}, 0.0);
  const Eigen::Isometry3d T_W_B = CameraPose({0.04, -0.02, -0.45}, 0.05, 0.03);  // 6.7 cm, 3.4 deg
  PointPyramid target = Pyramid(RenderDepth(scene, k, T_W_A), k, false);
  TransformPyramid(T_W_A, target);
  const PointPyramid source = Pyramid(RenderDepth(scene, k, T_W_B), k, false);
  const ProjectiveIcpResult r = AlignProjective(source, target, T_W_A, T_W_A);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(TranslationError(r.T_W_C, T_W_B), 0.001);
  EXPECT_LT(RotationErrorDeg(r.T_W_C, T_W_B), 0.1);
  EXPECT_GT(r.inlier_ratio, 0.8);
  EXPECT_LT(r.rmse_m, 0.001);
  EXPECT_GT(r.conditioning, 0.01);
}

// A frame against itself at its own pose: every valid pixel associates with
// itself (distance 0, the same normal), so the inliers are exactly the valid
// pixels, none lost in the last, partial 256-point chunk and none added by
// its padding; the RMSE is 0 and the pose stays.
TEST(ProjectiveIcp, AFrameAgainstItselfAssociatesEveryValidPixel) {
  const Intrinsics k;
  const Eigen::Isometry3d T_W_A = CameraPose({0.0, 0.0, -0.5}, 0.2);
  const PointPyramid source = Pyramid(RenderDepth(FurnishedRoom(), k, T_W_A, 0.0015, 0.02, 3), k, true);
  PointPyramid target = source;
  TransformPyramid(T_W_A, target);
  const ProjectiveIcpResult r = AlignProjective(source, target, T_W_A, T_W_A);
  EXPECT_EQ(r.valid_source, source[0].CountValid());
  EXPECT_NE(r.valid_source % 256, 0);  // so the last chunk is padded
  EXPECT_EQ(r.inliers, r.valid_source);
  EXPECT_LT(r.rmse_m, 1e-6);
  EXPECT_LT(TranslationError(r.T_W_C, T_W_A), 1e-6);
  EXPECT_LT(RotationErrorDeg(r.T_W_C, T_W_A), 1e-4);
}

TEST(ProjectiveIcp, RecoversMotionOfNoisyPairWithTheFilter) {
  const Intrinsics k;
  const auto scene = FurnishedRoom();
  const Eigen::Isometry3d T_W_A = CameraPose({0.0, 0.0, -0.5}, 0.0);
  const Eigen::Isometry3d T_W_B = CameraPose({0.03, 0.01, -0.47}, -0.04, 0.02);
  const cv::Mat a = RenderDepth(scene, k, T_W_A, 0.003, 0.02, 1), b = RenderDepth(scene, k, T_W_B, 0.003, 0.02, 2);
  PointPyramid target = Pyramid(a, k, true);
  TransformPyramid(T_W_A, target);
  const ProjectiveIcpResult r = AlignProjective(Pyramid(b, k, true), target, T_W_A, T_W_A);
  EXPECT_LT(TranslationError(r.T_W_C, T_W_B), 0.001);
  EXPECT_LT(RotationErrorDeg(r.T_W_C, T_W_B), 0.1);
}

TEST(ProjectiveIcp, PlaneIsDegenerateAndEmptyInputIsNotConverged) {
  const Intrinsics k;
  const Eigen::Isometry3d T_W_A = CameraPose({0.0, 0.0, 0.0}, 0.0);
  PointPyramid target = Pyramid(RenderDepth(testing::Wall(), k, T_W_A), k, false);
  TransformPyramid(T_W_A, target);
  const PointPyramid source = Pyramid(RenderDepth(testing::Wall(), k, CameraPose({0.02, 0, 0}, 0.0)), k, false);
  const ProjectiveIcpResult r = AlignProjective(source, target, T_W_A, T_W_A);
  EXPECT_LT(r.conditioning, 1e-4);

  const ProjectiveIcpResult empty = AlignProjective({}, target, T_W_A, T_W_A);
  EXPECT_FALSE(empty.converged);
  EXPECT_EQ(empty.inliers, 0);
  const PointPyramid no_depth = Pyramid(cv::Mat(k.height, k.width, CV_16UC1, cv::Scalar(0)), k, true);
  const ProjectiveIcpResult none = AlignProjective(no_depth, target, T_W_A, T_W_A);
  EXPECT_FALSE(none.converged);
  EXPECT_TRUE(none.T_W_C.isApprox(T_W_A));
}

TEST(IntensityPyramid, HalvesByBlockMeansAndTakesCentralDifferences) {
  // Grey 0, 51, 102, ... along u (a ramp), constant along v; 8x4 pixels.
  cv::Mat grey(4, 8, CV_8UC1);
  for (int v = 0; v < 4; ++v)
    for (int u = 0; u < 8; ++u) grey.at<uint8_t>(v, u) = static_cast<uint8_t>(u * 51 % 256);
  const IntensityPyramid full = BuildIntensityPyramid(grey, 0, 2);
  ASSERT_EQ(full.size(), 2u);
  EXPECT_EQ(full[0].width, 8);
  EXPECT_EQ(full[0].height, 4);
  EXPECT_FLOAT_EQ(full[0].intensity[1 * 8 + 2], 102 / 255.0f);
  EXPECT_FLOAT_EQ(full[0].grad_u[1 * 8 + 2], 51 / 255.0f);  // (153 - 51) / 2
  EXPECT_FLOAT_EQ(full[0].grad_v[1 * 8 + 2], 0.0f);
  EXPECT_FLOAT_EQ(full[0].grad_u[0], 0.0f);  // border
  // Level 1: 4x2, each pixel the mean of a 2x2 block: (0 + 51) / 2 = 25.5.
  EXPECT_EQ(full[1].width, 4);
  EXPECT_EQ(full[1].height, 2);
  EXPECT_FLOAT_EQ(full[1].intensity[0], 25.5f / 255.0f);
  EXPECT_FLOAT_EQ(full[1].intensity[1], 127.5f / 255.0f);
  // One halving first: level 0 is the 4x2 image; colour goes through grey.
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  const IntensityPyramid halved = BuildIntensityPyramid(bgr, 1, 1);
  ASSERT_EQ(halved.size(), 1u);
  EXPECT_EQ(halved[0].width, 4);
  EXPECT_NEAR(halved[0].intensity[1], 127.5f / 255.0f, 1e-6);
  EXPECT_TRUE(BuildIntensityPyramid(cv::Mat(), 0, 3).empty());
}

TEST(LocalModel, RenderReproducesTheInsertedView) {
  const Intrinsics k;
  const Eigen::Isometry3d T_W_A = CameraPose({0.0, 0.0, -0.5}, 0.2);
  PointPyramid view = Pyramid(RenderDepth(FurnishedRoom(), k, T_W_A), k, false);
  LocalModel model(0.01, 10);
  model.Insert(view[0], T_W_A, 0);  // camera-frame points placed by the pose
  TransformPyramid(T_W_A, view);     // compared in W below
  EXPECT_GT(model.size(), 5000u);
  const PointPyramid rendered = model.Render(T_W_A, HalvedIntrinsics(k), 3, 0);
  ASSERT_EQ(rendered.size(), 3u);
  // Most pixels are covered, and each rendered point lies on the plane of
  // the original pixel (within the voxel size).
  int covered = 0, close = 0, valid = 0;
  for (size_t i = 0; i < view[0].points.size(); ++i) {
    if (!view[0].Valid(static_cast<int>(i))) continue;
    ++valid;
    if (!rendered[0].Valid(static_cast<int>(i))) continue;
    ++covered;
    close += std::abs(view[0].normals[i].dot(rendered[0].points[i] - view[0].points[i])) < 0.005;
  }
  EXPECT_GT(covered, 0.9 * valid);
  EXPECT_GT(close, 0.95 * covered);
  // Pruning forgets voxels unseen for longer than the window.
  model.Prune(5);
  EXPECT_GT(model.size(), 5000u);
  model.Prune(20);
  EXPECT_EQ(model.size(), 0u);
  EXPECT_EQ(model.Render(T_W_A, HalvedIntrinsics(k), 3, 20)[0].CountValid(), 0);
}


// A 20 x 20 cm patch of the plane z = 1.005 m (inside one layer of 2 cm
// voxels), one point per 2 mm, as a point map in W.
PointMap PlanePatch(const Eigen::Vector3f& normal) {
  PointMap map;
  map.width = map.height = 100;
  for (int v = 0; v < map.height; ++v) {
    for (int u = 0; u < map.width; ++u) {
      const float x = 0.001f + 0.002f * u, y = 0.001f + 0.002f * v;
      // z on the plane through (0.1, 0.1, 1.005) with this normal
      const float z = 1.005f - (normal.x() * (x - 0.1f) + normal.y() * (y - 0.1f)) / normal.z();
      map.points.emplace_back(x, y, z);
      map.normals.push_back(normal);
    }
  }
  return map;
}

TEST(LocalModel, SampleSurfacesCoversThePlanesEvenlyAndStaysOnThem) {
  LocalModel model(0.02, 10);
  model.Insert(PlanePatch(Eigen::Vector3f(0, 0, -1)), Eigen::Isometry3d::Identity(), 0);
  std::vector<Eigen::Vector3f> a, b, c;
  model.SampleSurfaces(0, 0.002, 1, a);
  model.SampleSurfaces(0, 0.002, 1, b);
  model.SampleSurfaces(0, 0.002, 2, c);
  // 0.04 m^2 at one point per (2 mm)^2.
  EXPECT_NEAR(static_cast<double>(a.size()), 10000.0, 500.0);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // Evenly: every 1 x 1 cm square of the patch gets its share (25).
  std::vector<int> per_square(400, 0);
  for (const auto& p : a) {
    EXPECT_NEAR(p.z(), 1.005f, 1e-5f);
    ASSERT_TRUE(p.x() >= 0 && p.x() <= 0.2f && p.y() >= 0 && p.y() <= 0.2f) << p.transpose();
    ++per_square[std::min(19, static_cast<int>(p.y() / 0.01f)) * 20 + std::min(19, static_cast<int>(p.x() / 0.01f))];
  }
  EXPECT_GE(*std::min_element(per_square.begin(), per_square.end()), 12);
  EXPECT_LE(*std::max_element(per_square.begin(), per_square.end()), 40);

  // A slanted plane: the samples lie on it.
  LocalModel slanted(0.02, 10);
  const Eigen::Vector3f n = Eigen::Vector3f(0.0f, 0.5f, -1.0f).normalized();
  slanted.Insert(PlanePatch(n), Eigen::Isometry3d::Identity(), 0);
  slanted.SampleSurfaces(0, 0.002, 1, a);
  EXPECT_GT(a.size(), 5000u);
  for (const auto& p : a) EXPECT_NEAR(n.dot(p - Eigen::Vector3f(0.1f, 0.1f, 1.005f)), 0.0f, 1e-5f);
  // Voxels outside the window are not sampled.
  model.SampleSurfaces(20, 0.002, 1, a);
  EXPECT_TRUE(a.empty());
}

}  // namespace
}  // namespace semap
