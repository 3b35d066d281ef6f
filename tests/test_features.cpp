// The feature front end of registration (features.hpp): ORB, RANSAC and
// the sub-pixel refinement on rendered colour + depth views 10, 20 and 30
// degrees apart, RANSAC on
// hand-made point sets with a known motion and gross outliers, the lifting
// of keypoints with full and half resolution depth, and empty input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "semap/base/error.hpp"
#include "semap/registration/features.hpp"
#include "semap/registration/point_map.hpp"
#include "semap/registration/projective_icp.hpp"
#include "semap/synth/synth.hpp"
#include "support/synthetic_scene.hpp"

namespace semap {
namespace {

using testing::RotationErrorDeg;
using testing::TranslationError;

constexpr double kDeg = M_PI / 180.0;

/// A room of 4 x 4 x 2.8 m whose walls x = 0, y = 0 and y = 4 are tiled
/// with 0.4 m posters (2 mm thick, so no depth edge worth the name) of
/// random colour and a grain, checker or stripe pattern.
SynthScene PosterRoom() {
  SynthScene scene = MakeEmptyRoom(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 4, 2.8)));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> albedo(0.2f, 0.9f);
  const Pattern patterns[] = {Pattern::kGrain, Pattern::kChecker, Pattern::kGrain, Pattern::kStripes};
  int n = 0;
  for (double along_m = 0.25; along_m < 3.8; along_m += 0.45) {
    for (double z_m = 0.3; z_m < 2.6; z_m += 0.45, ++n) {
      for (int wall = 0; wall < 3; ++wall) {
        Shape s;
        s.kind = ShapeKind::kBox;
        s.center_W = wall == 0 ? Eigen::Vector3d(0.001, along_m, z_m)
                               : Eigen::Vector3d(along_m, wall == 1 ? 3.999 : 0.001, z_m);
        s.half_m = wall == 0 ? Eigen::Vector3d(0.001, 0.2, 0.2) : Eigen::Vector3d(0.2, 0.001, 0.2);
        s.albedo_rgb = Eigen::Vector3f(albedo(rng), albedo(rng), albedo(rng));
        s.pattern = patterns[(n + wall) % 4];
        s.pattern_m = 0.02 + 0.01 * ((n * 7 + wall) % 4);
        scene.shapes.push_back(s);
      }
    }
  }
  return scene;
}

/// Two noise-free colour + depth views (640x480) turned by 10, 20 and 30
/// degrees about the vertical and 7 cm apart; the default configuration
/// (its depth noise model is that of a real sensor, so the noise-free depth
/// gets no more weight than real depth would).
///
/// The poster room, 1.3-1.5 m from its textured walls (a wall-on view, a
/// corner, another wall): the features' estimate (RANSAC, then the sub-pixel
/// refinement) must be within 5 mm and 0.3 degrees of the truth (measured
/// 0.4-3.8 mm, 0.01-0.14 degrees). RANSAC alone is up to 11 mm and 0.45
/// degrees off at the corner: ORB keypoints are as exact as their pyramid
/// level.
///
/// The synthetic office from its spin centre facing the bookcase and sofa
/// wall, 2.6-3.1 m away, its wood textures striped: there the estimate must
/// be within 1 cm / 0.3 degrees (measured 8.8-9.5 mm, 0.15-0.21 degrees;
/// RANSAC alone 10-35 mm, 0.2-0.66 degrees:
/// before a far flat wall a sideways step and a turn look alike, and depth
/// noise at 3 m is 9 times that at 1 m), and the dense step from it, as the
/// tracker runs it on registered colour, within 5 mm / 0.3 degrees.
TEST(Features, PairsTenToThirtyDegreesApartGiveTheMotionWithin5MmAnd03Deg) {
  struct Case {
    std::string name;
    SynthScene scene;
    Eigen::Vector3d position_W;
    double yaw_deg, pitch_deg;
    double max_translation_m;  ///< of the features' estimate
  };
  const SynthScene office = MakeScene("office");
  const Case cases[] = {{"office, spin centre facing west", office, office.spin_center_W, 180, -5, 0.01},
                        {"poster room, west wall", PosterRoom(), {1.5, 2.0, 1.3}, 180, -5, 0.005},
                        {"poster room, north-west corner", PosterRoom(), {1.3, 2.7, 1.3}, 135, -5, 0.005},
                        {"poster room, north wall", PosterRoom(), {2.0, 2.5, 1.3}, 90, 0, 0.005}};
  const Intrinsics k = SynthIntrinsics(640, 480);
  const Eigen::Vector3d step_W(0.05, -0.04, 0.03);  // 7.1 cm
  for (const Case& c : cases) {
    const Eigen::Isometry3d T_W_A = LookPose(c.position_W, c.yaw_deg * kDeg, c.pitch_deg * kDeg);
    const RenderedView a = RenderView(c.scene, k, T_W_A);
    const FrameFeatures features_a = ExtractFeatures(a.color, a.depth_m, k);
    for (const double angle_deg : {10.0, 20.0, 30.0}) {
      const Eigen::Isometry3d T_W_B =
          LookPose(c.position_W + step_W, (c.yaw_deg + angle_deg) * kDeg, c.pitch_deg * kDeg);
      const Eigen::Isometry3d T_A_B = T_W_A.inverse() * T_W_B;
      ASSERT_NEAR(RotationErrorDeg(Eigen::Isometry3d::Identity(), T_A_B), angle_deg, 1e-9);
      const RenderedView b = RenderView(c.scene, k, T_W_B);
      const RigidEstimate e = EstimateMotion(features_a, ExtractFeatures(b.color, b.depth_m, k));
      const std::string what = c.name + ", " + std::to_string(static_cast<int>(angle_deg)) + " deg: " +
                               std::to_string(e.inliers) + " of " + std::to_string(e.matches) + " matches, " +
                               std::to_string(e.refined) + " tracks";
      EXPECT_TRUE(e.ok) << what;
      EXPECT_GE(e.refined, 20) << what;
      EXPECT_LE(TranslationError(e.T_A_B, T_A_B), c.max_translation_m) << what;
      EXPECT_LE(RotationErrorDeg(e.T_A_B, T_A_B), 0.3) << what;
      // The dense step from the guess as the tracker runs it on registered
      // colour: B's points against A's (A as the world), with the
      // photometric term against A's image (a flat wall leaves directions to it).
      const PointPyramid points_A = BuildPointPyramid(a.depth_m, k, 3);
      const PointPyramid points_B = BuildPointPyramid(b.depth_m, k, 3);
      const PhotometricReference reference{BuildIntensityPyramid(a.color, 0, 3), points_A,
                                           Eigen::Isometry3d::Identity()};
      const IntensityPyramid intensity_B = BuildIntensityPyramid(b.color, 0, 3);
      ProjectiveIcpConfig dense;
      dense.noise_exponent = 0;  // noise-free depth
      dense.photometric_scale_m = 0.1;
      const ProjectiveIcpResult r = AlignProjective(points_B, points_A, Eigen::Isometry3d::Identity(), e.T_A_B, dense,
                                                    &intensity_B, &reference);
      EXPECT_LE(TranslationError(r.T_W_C, T_A_B), 0.005) << what;
      EXPECT_LE(RotationErrorDeg(r.T_W_C, T_A_B), 0.3) << what;
    }
  }
}

/// Without the images (a keyframe drops them) the estimate is RANSAC's,
/// unrefined; with them the refinement improves on it: the corner of the
/// poster room 10 degrees apart (RANSAC 7.1 mm off, refined 0.4 mm).
TEST(Features, TheRefinementNeedsTheImagesAndImprovesOnRansac) {
  const Intrinsics k = SynthIntrinsics(640, 480);
  const SynthScene room = PosterRoom();
  const Eigen::Isometry3d T_W_A = LookPose({1.3, 2.7, 1.3}, 135 * kDeg, -5 * kDeg);
  const Eigen::Isometry3d T_W_B = LookPose(Eigen::Vector3d(1.35, 2.66, 1.33), 145 * kDeg, -5 * kDeg);
  const RenderedView a = RenderView(room, k, T_W_A), b = RenderView(room, k, T_W_B);
  const FrameFeatures fa = ExtractFeatures(a.color, a.depth_m, k), fb = ExtractFeatures(b.color, b.depth_m, k);
  ASSERT_FALSE(fa.grey.empty());
  FrameFeatures fb_bare = fb;
  fb_bare.grey.release();
  const RigidEstimate refined = EstimateMotion(fa, fb), bare = EstimateMotion(fa, fb_bare);
  ASSERT_TRUE(refined.ok);
  ASSERT_TRUE(bare.ok);
  EXPECT_EQ(bare.refined, 0);
  EXPECT_GT(refined.refined, 0);
  EXPECT_EQ(bare.inliers, refined.inliers);  // the RANSAC verdict is the same
  const Eigen::Isometry3d T_A_B = T_W_A.inverse() * T_W_B;
  EXPECT_LT(TranslationError(refined.T_A_B, T_A_B), 0.5 * TranslationError(bare.T_A_B, T_A_B));
  EXPECT_LT(TranslationError(refined.T_A_B, T_A_B), 0.002);
}

/// T_A_B of the hand-made tests: 25 degrees about (1, 2, 3), 23 cm away.
Eigen::Isometry3d KnownMotion() {
  Eigen::Isometry3d T_A_B = Eigen::Isometry3d::Identity();
  T_A_B.linear() = Eigen::AngleAxisd(25 * kDeg, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T_A_B.translation() = Eigen::Vector3d(0.1, -0.2, 0.05);
  return T_A_B;
}

/// Points in front of camera B (x, y within +-0.6 m, z 1.2-2.4 m), the
/// first `inliers` mapped exactly into A by T_A_B, the rest moved 0.5-1 m
/// off in scattered directions (beyond the inlier gate of 3 cm x z^2 = 17
/// cm at 2.4 m): gross outliers.
struct Matches {
  std::vector<Eigen::Vector3f> points_A, points_B;
};

Matches MakeMatches(int inliers, int outliers, const Eigen::Isometry3d& T_A_B) {
  Matches m;
  for (int i = 0; i < inliers + outliers; ++i) {
    const Eigen::Vector3d p_B(-0.6 + 0.3 * (i % 5), -0.6 + 0.2 * ((i / 5) % 7), 1.2 + 0.05 * (i % 25));
    Eigen::Vector3d p_A = T_A_B * p_B;
    if (i >= inliers) {
      const Eigen::Vector3d direction(std::sin(1.7 * i), std::cos(2.3 * i), std::sin(0.9 * i + 1));
      p_A += (0.5 + 0.5 * ((i * 37) % 11) / 10.0) * direction.normalized();
    }
    m.points_B.push_back(p_B.cast<float>());
    m.points_A.push_back(p_A.cast<float>());
  }
  return m;
}

TEST(Features, RansacFindsTheExactMotionAmongFortyPercentGrossOutliers) {
  const Eigen::Isometry3d T_A_B = KnownMotion();
  const Matches m = MakeMatches(30, 20, T_A_B);
  const RigidEstimate e = EstimateRigidRansac(m.points_A, m.points_B);
  EXPECT_TRUE(e.ok);
  EXPECT_EQ(e.matches, 50);
  EXPECT_EQ(e.inliers, 30);
  EXPECT_LT(TranslationError(e.T_A_B, T_A_B), 1e-5);
  EXPECT_LT(RotationErrorDeg(e.T_A_B, T_A_B) * kDeg, 1e-5);  // [rad]
  EXPECT_LT(e.rmse_m, 1e-5);
}

TEST(Features, RansacWithTooFewInliersGivesNoEstimate) {
  const Eigen::Isometry3d T_A_B = KnownMotion();
  // 15 exact matches: the motion is found but 15 < min_inliers = 20.
  const Matches few = MakeMatches(15, 0, T_A_B);
  const RigidEstimate e = EstimateRigidRansac(few.points_A, few.points_B);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.inliers, 15);
  EXPECT_LT(TranslationError(e.T_A_B, T_A_B), 1e-5);
  // 22 inliers are enough, but not as 22 / 92 = 0.239 of the matches (< 0.25).
  const Matches diluted = MakeMatches(22, 70, T_A_B);
  const RigidEstimate d = EstimateRigidRansac(diluted.points_A, diluted.points_B);
  EXPECT_FALSE(d.ok);
  EXPECT_EQ(d.matches, 92);
  EXPECT_EQ(d.inliers, 22);
  // The same 22 among 40 outliers (0.355) pass.
  const Matches enough = MakeMatches(22, 40, T_A_B);
  EXPECT_TRUE(EstimateRigidRansac(enough.points_A, enough.points_B).ok);
  FeatureConfig lenient;
  lenient.min_inliers = 15;
  EXPECT_TRUE(EstimateRigidRansac(few.points_A, few.points_B, lenient).ok);
}

TEST(Features, RansacOnEmptyOrMismatchedInput) {
  const RigidEstimate none = EstimateRigidRansac({}, {});
  EXPECT_FALSE(none.ok);
  EXPECT_EQ(none.matches, 0);
  EXPECT_EQ(none.inliers, 0);
  EXPECT_TRUE(none.T_A_B.isApprox(Eigen::Isometry3d::Identity()));
  const Matches two = MakeMatches(2, 0, KnownMotion());
  const RigidEstimate e = EstimateRigidRansac(two.points_A, two.points_B);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.matches, 2);
  EXPECT_EQ(e.inliers, 0);
  const Matches m = MakeMatches(10, 0, KnownMotion());
  std::vector<Eigen::Vector3f> shorter = m.points_B;
  shorter.pop_back();
  EXPECT_THROW(EstimateRigidRansac(m.points_A, shorter), Error);
  EXPECT_THROW(EstimateRigidRansac({}, m.points_B), Error);
  EXPECT_FALSE(EstimateMotion(FrameFeatures{}, FrameFeatures{}).ok);
}

/// A grey image of random 8 px blocks (plenty of corners), 640x480.
cv::Mat Blocks() {
  cv::Mat small(60, 80, CV_8UC1);
  cv::RNG rng(5);
  rng.fill(small, cv::RNG::UNIFORM, 0, 256);
  cv::Mat grey;
  cv::resize(small, grey, cv::Size(640, 480), 0, 0, cv::INTER_NEAREST);
  return grey;
}

// A wall 2 m away: each keypoint is lifted to z = 2 and x = (u - cx) / fx *
// 2, y likewise, whether the depth has the image's resolution or half of it.
TEST(Features, KeypointsAreLiftedWithFullOrHalfResolutionDepth) {
  const Intrinsics k = SynthIntrinsics(640, 480);
  const cv::Mat grey = Blocks();
  const FrameFeatures full = ExtractFeatures(grey, cv::Mat(480, 640, CV_32FC1, cv::Scalar(2.0f)), k);
  const FrameFeatures half = ExtractFeatures(grey, cv::Mat(240, 320, CV_32FC1, cv::Scalar(2.0f)), k);
  ASSERT_GE(full.size(), 100u);
  ASSERT_EQ(half.size(), full.size());
  EXPECT_EQ(full.descriptors.rows, static_cast<int>(full.size()));
  EXPECT_EQ(full.pixels.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) {
    const cv::Point2f& p = full.pixels[i];
    EXPECT_FLOAT_EQ(full.points_C[i].z(), 2.0f);
    EXPECT_NEAR(full.points_C[i].x(), (p.x - k.cx) / k.fx * 2.0, 1e-5);
    EXPECT_NEAR(full.points_C[i].y(), (p.y - k.cy) / k.fy * 2.0, 1e-5);
    EXPECT_EQ(half.points_C[i], full.points_C[i]);
  }
  // A colour image gives the keypoints of its grey version.
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(ExtractFeatures(bgr, cv::Mat(480, 640, CV_32FC1, cv::Scalar(2.0f)), k).size(), full.size());
  // Keypoints without depth are dropped: only the right half has depth here.
  cv::Mat right(480, 640, CV_32FC1, cv::Scalar(0.0f));
  right.colRange(320, 640).setTo(2.0f);
  const FrameFeatures kept = ExtractFeatures(grey, right, k);
  EXPECT_GT(kept.size(), 0u);
  EXPECT_LT(kept.size(), full.size());
  for (const cv::Point2f& p : kept.pixels) EXPECT_GE(p.x, 319.5f);
}

TEST(Features, EmptyImagesGiveNoFeatures) {
  const Intrinsics k = SynthIntrinsics(640, 480);
  const cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(2.0f));
  EXPECT_TRUE(ExtractFeatures(cv::Mat(), cv::Mat(), k).empty());
  EXPECT_TRUE(ExtractFeatures(cv::Mat(), depth, k).empty());
  EXPECT_TRUE(ExtractFeatures(Blocks(), cv::Mat(), k).empty());
  // No depth anywhere, or no corner anywhere.
  const FrameFeatures no_depth = ExtractFeatures(Blocks(), cv::Mat(480, 640, CV_32FC1, cv::Scalar(0.0f)), k);
  EXPECT_TRUE(no_depth.empty());
  EXPECT_EQ(no_depth.descriptors.rows, 0);
  EXPECT_TRUE(ExtractFeatures(cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)), depth, k).empty());
}

}  // namespace
}  // namespace semap
