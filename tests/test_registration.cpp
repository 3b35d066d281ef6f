#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "semap/base/error.hpp"
#include "semap/registration/tracker.hpp"
#include "semap/io/rgbd.hpp"
#include "semap/io/sequence.hpp"
#include "semap/eval/trajectory_eval.hpp"
#include "support/synthetic_scene.hpp"

namespace semap {
namespace {

using testing::CameraPose;
using testing::FurnishedRoom;
using testing::RenderDepth;

using testing::RotationErrorDeg;
using testing::TranslationError;

TEST(Registration, ParsesMethodNames) {
  for (const std::string& name : IcpMethodNames()) EXPECT_EQ(ToString(ParseIcpMethod(name)), name);
  EXPECT_EQ(ParseIcpMethod("gicp"), IcpMethod::kGicp);
  EXPECT_EQ(RegistrationConfig{}.method, IcpMethod::kProjective);
  try {
    ParseIcpMethod("ndt");
    FAIL() << "expected UsageError";
  } catch (const UsageError& e) {
    EXPECT_EQ(e.field(), "--icp");
  }
}

TEST(Registration, ValidateNamesTheFlag) {
  const auto field_of = [](const RegistrationConfig& c) {
    try {
      Validate(c);
    } catch (const UsageError& e) {
      return e.field();
    }
    return std::string();
  };
  RegistrationConfig c;
  EXPECT_EQ(field_of(c), "");
  c.voxel_m = 0;
  EXPECT_EQ(field_of(c), "--icp-voxel");
  c = {}, c.max_rmse_m = -1;
  EXPECT_EQ(field_of(c), "--max-rmse");
  c = {}, c.min_inlier_ratio = 2;
  EXPECT_EQ(field_of(c), "--min-inlier-ratio");
  c = {}, c.max_depth_m = c.min_depth_m;
  EXPECT_EQ(field_of(c), "--icp-max-depth");
  c = {}, c.depth_filter.sigma_depth_m = 0;
  EXPECT_EQ(field_of(c), "--depth-filter-sigma-depth");
  c = {}, c.voxel_m = 0;
  EXPECT_THROW(Tracker(Intrinsics{}, c), UsageError);
}

// Two noise-free frames of the furnished room 1.5 cm and 1.1 deg apart (a
// fast hand-held motion at 30 Hz); the second frame starts from the first
// frame's pose (no motion prior). `offset` moves both cameras by the same
// amount (metres in W, then yaw), so the same motion is seen from elsewhere.
struct Pair {
  explicit Pair(const Eigen::Vector3d& offset_m = Eigen::Vector3d::Zero(), double offset_yaw_rad = 0.0)
      : T_W_A(CameraPose(Eigen::Vector3d(0.0, 0.0, -0.5) + offset_m, offset_yaw_rad)),
        T_W_B(CameraPose(Eigen::Vector3d(0.01, -0.008, -0.49) + offset_m, 0.015 + offset_yaw_rad, 0.012)),
        a(RenderDepth(FurnishedRoom(), k, T_W_A)),
        b(RenderDepth(FurnishedRoom(), k, T_W_B)) {}
  Intrinsics k;
  Eigen::Isometry3d T_W_A, T_W_B;
  cv::Mat a, b;
};

FrameRegistration RegisterSecondFrame(const Pair& pair, IcpMethod method, double noise_exponent = 2.0) {
  RegistrationConfig config;
  config.method = method;
  config.noise_exponent = noise_exponent;
  config.initial_T_W_C = pair.T_W_A;
  Tracker tracker(pair.k, config);
  const FrameRegistration first = tracker.Track(0.0, pair.a);
  EXPECT_TRUE(first.T_W_C.isApprox(pair.T_W_A));
  EXPECT_FALSE(first.fallback);
  return tracker.Track(1.0 / 30, pair.b);
}

class EveryMethod : public ::testing::TestWithParam<IcpMethod> {};

// The 1 mm / 0.1 deg for every method, with the defaults (2 cm
// voxels, 160x120 finest level). Measured: projective 0.54 mm / 0.006 deg
// (0.25 mm with noise_exponent 0, the right model for noise-free frames),
// PCL point-to-plane 0.27 mm / 0.003 deg, GICP 0.25 mm / 0.004 deg, PCL
// point-to-point 0.50 mm / 0.021 deg in its 30 iterations, 0.73 mm run to
// convergence (41 mm with plain voxel clouds; see AlignPcl).
TEST_P(EveryMethod, RecoversKnownMotionBetweenTwoSyntheticFrames) {
  static const Pair pair;
  const FrameRegistration r = RegisterSecondFrame(pair, GetParam());
  EXPECT_LT(TranslationError(r.T_W_C, pair.T_W_B), 0.001) << ToString(GetParam());
  EXPECT_LT(RotationErrorDeg(r.T_W_C, pair.T_W_B), 0.1) << ToString(GetParam());
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.valid_depth_pixels, 0.8 * pair.k.width * pair.k.height);  // the rest is beyond 4 m
  EXPECT_FALSE(r.fallback) << r.failure;
  EXPECT_EQ(r.failure, "");
  EXPECT_GT(r.inlier_ratio, 0.5);
  EXPECT_LT(r.rmse_m, 0.003);
  EXPECT_GT(r.conditioning, 0.005);
}

// Noisy frames (1.5 mm at 1 m, growing as z^2; 2 % holes): weighting the
// residuals by that noise model recovers the motion three times better than
// treating every residual alike (measured 8.6 mm / 0.15 deg against 25.6 mm
// / 0.44 deg). Both errors come from the 4 m depth cut, not from the
// one-frame model: the room's far walls cross 4 m, and a cut on noisy
// readings keeps the ones that fell short, biased toward the camera. Frame
// to frame the pair gives the same errors; with the cut at 8 m, 0.4 and
// 0.25 mm; cutting after the depth filter instead, 0.3 and 1.4 mm.
TEST(Tracker, NoiseWeightingRecoversTheMotionOfANoisyPairBetter) {
  Pair pair;
  pair.a = RenderDepth(FurnishedRoom(), pair.k, pair.T_W_A, 0.0015, 0.02, 7);
  pair.b = RenderDepth(FurnishedRoom(), pair.k, pair.T_W_B, 0.0015, 0.02, 8);
  const FrameRegistration weighted = RegisterSecondFrame(pair, IcpMethod::kProjective);
  const FrameRegistration plain = RegisterSecondFrame(pair, IcpMethod::kProjective, 0.0);
  EXPECT_FALSE(weighted.fallback) << weighted.failure;
  EXPECT_LT(TranslationError(weighted.T_W_C, pair.T_W_B), 0.012);
  EXPECT_LT(RotationErrorDeg(weighted.T_W_C, pair.T_W_B), 0.2);
  EXPECT_LT(2 * TranslationError(weighted.T_W_C, pair.T_W_B), TranslationError(plain.T_W_C, pair.T_W_B));
}

// The same motion seen from four other places. Projective, point-to-plane
// and GICP stay within 1 mm everywhere (measured at most 0.45 mm over seven
// places). Point-to-point does not: 0.26-2.5 mm over the same seven places
// in its 30 iterations (0.8-2.8 mm run to convergence), because its
// nearest-neighbour pairs stay biased by the sampling; it is held to 3 mm
// here, a bound that still catches a broken alignment.
TEST_P(EveryMethod, RecoversTheMotionFromOtherViewpoints) {
  const double max_error_m = GetParam() == IcpMethod::kPointToPoint ? 0.003 : 0.001;
  const std::pair<Eigen::Vector3d, double> offsets[] = {{{0.003, 0.007, 0.0}, 0.0},
                                                        {{0.0, -0.005, -0.009}, 0.0},
                                                        {{0.0, 0.0, 0.0}, 0.05},
                                                        {{0.02, 0.0, 0.0}, -0.08}};
  for (const auto& [offset_m, yaw_rad] : offsets) {
    const Pair pair(offset_m, yaw_rad);
    // These frames are noise-free, so projective runs unweighted here; with
    // the default z^2 noise weighting it measured 0.10-1.01 mm (the far walls
    // that fix the pose count less). NoisyPair below covers the default.
    const FrameRegistration r = RegisterSecondFrame(pair, GetParam(), 0.0);
    EXPECT_LT(TranslationError(r.T_W_C, pair.T_W_B), max_error_m) << offset_m.transpose() << " yaw " << yaw_rad;
    EXPECT_LT(RotationErrorDeg(r.T_W_C, pair.T_W_B), 0.1) << offset_m.transpose() << " yaw " << yaw_rad;
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, EveryMethod,
                         ::testing::Values(IcpMethod::kProjective, IcpMethod::kPointToPoint,
                                           IcpMethod::kPointToPlane, IcpMethod::kGicp),
                         [](const auto& info) {
                           std::string name = ToString(info.param);
                           for (char& c : name) c = c == '-' ? '_' : c;
                           return name;
                         });

TEST(Tracker, FrameWithoutValidDepthIsFlaggedAndKeepsTheMotionPrior) {
  const Intrinsics k;
  const auto scene = FurnishedRoom();
  // Constant velocity: 1 cm per frame along x.
  const auto pose = [](int i) { return CameraPose({0.01 * i, 0.0, -0.5}, 0.0); };
  Tracker tracker(k, RegistrationConfig{});
  const FrameRegistration f0 = tracker.Track(0.0, RenderDepth(scene, k, pose(0)));
  const FrameRegistration f1 = tracker.Track(0.1, RenderDepth(scene, k, pose(1)));
  ASSERT_FALSE(f1.fallback) << f1.failure;
  // Frame 2 has no depth at all: flagged, pose = constant-velocity prediction.
  const FrameRegistration f2 = tracker.Track(0.2, cv::Mat(k.height, k.width, CV_16UC1, cv::Scalar(0)));
  EXPECT_TRUE(f2.fallback);
  EXPECT_FALSE(f2.converged);
  EXPECT_EQ(f2.valid_depth_pixels, 0);
  EXPECT_NE(f2.failure.find("valid depth"), std::string::npos) << f2.failure;
  EXPECT_TRUE(f2.T_W_C.matrix().allFinite());
  const Eigen::Isometry3d expected = f1.T_W_C * (f0.T_W_C.inverse() * f1.T_W_C);
  EXPECT_LT(TranslationError(f2.T_W_C, expected), 1e-9);
  // An empty image is the same case; an external prior is the fallback.
  Eigen::Isometry3d prior = pose(3) * pose(0).inverse();
  const FrameRegistration f3 = tracker.Track(0.3, cv::Mat(), prior);
  EXPECT_TRUE(f3.fallback);
  EXPECT_TRUE(f3.T_W_C.isApprox(prior));
  // Depth is back: tracking resumes from the prior, against the model.
  const FrameRegistration f4 = tracker.Track(0.4, RenderDepth(scene, k, pose(4)));
  EXPECT_FALSE(f4.fallback) << f4.failure;
  EXPECT_LT(TranslationError(f4.T_W_C, pose(0).inverse() * pose(4)), 0.002);
}

TEST(Tracker, FirstFramesWithoutDepthThenTrackingStarts) {
  const Intrinsics k;
  const auto scene = FurnishedRoom();
  const auto pose = [](int i) { return CameraPose({0.005 * i, 0.0, -0.5}, 0.0); };
  Tracker tracker(k, RegistrationConfig{});
  const FrameRegistration f0 = tracker.Track(0.0, cv::Mat(k.height, k.width, CV_16UC1, cv::Scalar(0)));
  EXPECT_TRUE(f0.fallback);
  EXPECT_TRUE(f0.T_W_C.isApprox(Eigen::Isometry3d::Identity()));
  // The first frame with depth starts the model at the prior: flagged, since
  // it was not registered.
  const FrameRegistration f1 = tracker.Track(0.1, RenderDepth(scene, k, pose(1)));
  EXPECT_TRUE(f1.fallback);
  EXPECT_NE(f1.failure.find("no local model"), std::string::npos) << f1.failure;
  EXPECT_GT(tracker.ModelSize(), 1000u);
  const FrameRegistration f2 = tracker.Track(0.2, RenderDepth(scene, k, pose(2)));
  EXPECT_FALSE(f2.fallback) << f2.failure;
  EXPECT_LT(TranslationError(f2.T_W_C, pose(1).inverse() * pose(2)), 0.001);
}

TEST(Tracker, TexturelessPlaneIsFlaggedAsDegenerate) {
  const Intrinsics k;
  Tracker tracker(k, RegistrationConfig{});
  tracker.Track(0.0, RenderDepth(testing::Wall(), k, CameraPose({0, 0, 0}, 0)));
  const FrameRegistration r = tracker.Track(0.1, RenderDepth(testing::Wall(), k, CameraPose({0.03, 0, 0.01}, 0)));
  EXPECT_TRUE(r.fallback);
  EXPECT_NE(r.failure.find("degenerate"), std::string::npos) << r.failure;
  EXPECT_LT(r.conditioning, RegistrationConfig{}.min_conditioning);
  EXPECT_TRUE(r.T_W_C.matrix().allFinite());
}

// Depth alone cannot see a slide along a flat wall; its texture can.
TEST(Tracker, PhotometricTermRecoversMotionAlongATexturedWall) {
  const Intrinsics k;
  RegistrationConfig config;
  config.photometric = PhotometricMode::kOn;
  config.photometric_scale_m = 0.1;
  const auto pose = [](int i) { return CameraPose({0.015 * i, -0.005 * i, 0.005 * i}, 0.004 * i); };
  const testing::SyntheticScene wall = testing::Wall();
  Tracker tracker(k, config);
  for (int i = 0; i < 4; ++i) {
    const FrameRegistration r = tracker.Track(0.1 * i, RenderDepth(wall, k, pose(i)), std::nullopt,
                                              testing::RenderWallTexture(wall, k, pose(i)));
    EXPECT_FALSE(r.fallback) << "frame " << i << ": " << r.failure;
    if (i > 0) EXPECT_GE(r.conditioning, config.min_conditioning) << "frame " << i;
    EXPECT_LT(TranslationError(r.T_W_C, pose(0).inverse() * pose(i)), 0.001) << "frame " << i;
    EXPECT_LT(RotationErrorDeg(r.T_W_C, pose(0).inverse() * pose(i)), 0.1) << "frame " << i;
  }
}

TEST(Tracker, RejectsColorOfWrongTypeOrSize) {
  const Intrinsics k;
  const cv::Mat depth = RenderDepth(testing::FurnishedRoom(), k, CameraPose({0, 0, 0}, 0));
  Tracker tracker(k, RegistrationConfig{});
  EXPECT_THROW(tracker.Track(0.0, depth, std::nullopt, cv::Mat(480, 640, CV_16UC1, cv::Scalar(1))), Error);
  EXPECT_THROW(tracker.Track(0.0, depth, std::nullopt, cv::Mat(240, 320, CV_8UC3, cv::Scalar(1, 1, 1))), Error);
}

TEST(Tracker, RejectsDepthOfWrongTypeOrSize) {
  Tracker tracker(Intrinsics{}, RegistrationConfig{});
  EXPECT_THROW(tracker.Track(0.0, cv::Mat(480, 640, CV_8UC1, cv::Scalar(1))), Error);
  EXPECT_THROW(tracker.Track(0.0, cv::Mat(240, 320, CV_16UC1, cv::Scalar(1))), Error);
}

TEST(Registration, WritesCsvAtomically) {
  const auto path = (std::filesystem::temp_directory_path() / "semap_test_registration.csv").string();
  std::vector<FrameRegistration> rows(2);
  rows[0].timestamp = 1.5;
  rows[0].converged = true;
  rows[1].timestamp = 1.6;
  rows[1].fallback = true;
  rows[1].failure = "inlier ratio 0.1, too low";
  WriteRegistrationCsv(path, rows);
  std::ifstream in(path);
  std::string header, line0, line1, extra;
  std::getline(in, header), std::getline(in, line0), std::getline(in, line1);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(header.rfind("timestamp,tx,ty,tz,qx,qy,qz,qw,converged,fallback,", 0), 0u);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(line1.begin(), line1.end(), ','));
  EXPECT_NE(line1.find("inlier ratio 0.1; too low"), std::string::npos);
  EXPECT_EQ(line0.rfind("1.500000,0,0,0,0,0,0,1,1,0,", 0), 0u) << line0;
  EXPECT_THROW(WriteRegistrationCsv("/nonexistent/dir/registration.csv", rows), Error);
}

TEST(Registration, ShortSyntheticWalkStaysUnderAteCeiling) {
  // 30 frames (1 s) of a walk through the furnished room with noisy depth
  // (sigma 1.5 mm at 1 m, growing with z^2) and 2 % holes.
  const Intrinsics k;
  const auto scene = FurnishedRoom();
  Tracker tracker(k, RegistrationConfig{});
  Trajectory est, gt;
  int failed = 0;
  for (int i = 0; i < 30; ++i) {
    const double t = i / 30.0;
    const Eigen::Isometry3d T_W_C =
        CameraPose({0.4 * std::sin(0.5 * t), 0.05 * std::sin(1.3 * t), -0.6 + 0.15 * t}, 0.25 * std::sin(0.4 * t));
    const FrameRegistration r = tracker.Track(t, RenderDepth(scene, k, T_W_C, 0.0015, 0.02, 100 + i));
    failed += r.fallback;
    est.push_back({t, r.T_W_C});
    gt.push_back({t, T_W_C});
  }
  EXPECT_EQ(failed, 0);
  const TrajectoryEvaluation e = EvaluateTrajectory(est, gt);
  EXPECT_LT(e.ate.rmse_m, 0.015);  // measured 1.0 cm
}

TEST(Registration, ShortRealSequenceStaysUnderAteCeiling) {
  const std::string dir = std::string(SEMAP_SHARED_DIR) + "/data/icl-livingroom";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " not available";
  const Sequence seq = OpenSequence(dir);
  ASSERT_TRUE(seq.groundtruth.has_value());
  Tracker tracker(seq.intrinsics, RegistrationConfig{});
  Trajectory est;
  int failed = 0;
  for (int i = 0; i < 30; ++i) {
    const FrameRegistration r = tracker.Track(seq.frames[i].timestamp, LoadRgbd(seq.frames[i], seq.intrinsics).depth);
    failed += r.fallback;
    est.push_back({r.timestamp, r.T_W_C});
  }
  EXPECT_EQ(failed, 0);
  const TrajectoryEvaluation e = EvaluateTrajectory(est, *seq.groundtruth);
  EXPECT_EQ(e.associated, 30);
  EXPECT_LT(e.ate.rmse_m, 0.01);  // measured 0.3 cm
}

}  // namespace
}  // namespace semap
