// Robust registration: the degeneracy-aware Gauss-Newton step on a flat wall
// (projective_icp.hpp), relocalization and the feature guess of the Tracker
// on rendered colour + depth sequences of the synthetic office, --photometric
// auto, loop closure on hand-made rows (loop_closure.hpp) and end to end on
// the `semap synth` spin through `semap map`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "semap/eval/trajectory_eval.hpp"
#include "semap/io/trajectory.hpp"
#include "semap/registration/depth_filter.hpp"
#include "semap/registration/loop_closure.hpp"
#include "semap/registration/projective_icp.hpp"
#include "semap/registration/tracker.hpp"
#include "semap/synth/synth.hpp"
#include "support/synthetic_scene.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

using testing::CameraPose;
using testing::RotationErrorDeg;
using testing::TranslationError;

constexpr double kDeg = M_PI / 180.0;

// ------------------------------------------------------------ the wall

/// The wall of testing::Wall() (the plane z = const of W, normal +z) 2 m
/// in front of the cameras.
testing::SyntheticScene WallAt2m() {
  testing::SyntheticScene wall = testing::Wall();
  wall.room_max_m.z() = 2.0;
  return wall;
}

/// The point pyramid of a depth image as the tracker builds it at 640x480:
/// halved once (the finest level 320x240 here), `filter`ed, three levels.
PointPyramid Pyramid_C(const cv::Mat& raw, const Intrinsics& k, bool filter) {
  cv::Mat half_m = HalveDepth(DepthToMetres(raw, k.depth_scale, 0.1, 8.0));
  if (filter) half_m = FilterDepth(half_m);
  return BuildPointPyramid(half_m, HalvedIntrinsics(k), 3);
}

/// Twist of the rotation R about the unit axis n (swing-twist
/// decomposition): the part of R that turns about n [rad].
double TwistAbout(const Eigen::Matrix3d& R, const Eigen::Vector3d& n) {
  const Eigen::Quaterniond q(R);
  return 2.0 * std::atan2(q.vec().dot(n), q.w());
}

/// A source frame of the wall registered against a target frame of it
/// seen from elsewhere (both oblique, so no normal is axis-aligned by
/// chance), from an initial guess moved from the truth in all six
/// directions: along the wall 4 cm in x, -3 cm in y and 2 deg about its
/// normal (directions the wall cannot fix), off it 2 cm along the normal
/// and 1 and -1.2 deg about x and y (directions it fixes). The increments of
/// AlignProjective are in W about the camera centre, so "along the wall" is
/// the camera centre's x and y and the twist about +z of W.
struct WallCase {
  Intrinsics k;  // 640x480
  Eigen::Isometry3d T_W_V = CameraPose({-0.02, 0.01, 0.0}, 0.12, -0.07);  // the target's view
  Eigen::Isometry3d T_W_C = CameraPose({0.03, -0.02, 0.05}, 0.03, -0.02);  // the source camera, truth
  Eigen::Isometry3d init_T_W_C = T_W_C;
  PointPyramid target_W, source_C;

  WallCase(double noise_1m, bool filter) {
    init_T_W_C.translation() += Eigen::Vector3d(0.04, -0.03, 0.02);
    init_T_W_C.linear() = (Eigen::AngleAxisd(2.0 * kDeg, Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(1.0 * kDeg, Eigen::Vector3d::UnitX()) *
                           Eigen::AngleAxisd(-1.2 * kDeg, Eigen::Vector3d::UnitY()))
                              .toRotationMatrix() *
                          T_W_C.linear();
    target_W = Pyramid_C(testing::RenderDepth(WallAt2m(), k, T_W_V, noise_1m, 0.0, 1), k, filter);
    TransformPyramid(T_W_V, target_W);
    source_C = Pyramid_C(testing::RenderDepth(WallAt2m(), k, T_W_C, noise_1m, 0.0, 2), k, filter);
  }
};

/// How far a result moved from the initial guess along the wall, and how
/// far it is from the truth off the wall.
struct WallMotion {
  double along_m = 0;        ///< camera centre moved in x, y of W [m]
  double twist_rad = 0;      ///< turned about the wall normal (|twist|) [rad]
  double normal_error_m = 0; ///< camera centre's distance to the wall, error [m]
  double tilt_error_rad = 0; ///< the wall normal seen from the camera, angle to the truth [rad]
};

WallMotion Measure(const WallCase& c, const ProjectiveIcpResult& r) {
  const Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();
  WallMotion m;
  m.along_m = (r.T_W_C.translation() - c.init_T_W_C.translation()).head<2>().norm();
  m.twist_rad = std::abs(TwistAbout(r.T_W_C.linear() * c.init_T_W_C.linear().transpose(), n_W));
  m.normal_error_m = std::abs(r.T_W_C.translation().z() - c.T_W_C.translation().z());
  const Eigen::Vector3d n_C = r.T_W_C.linear().transpose() * n_W, true_n_C = c.T_W_C.linear().transpose() * n_W;
  m.tilt_error_rad = std::atan2(n_C.cross(true_n_C).norm(), n_C.dot(true_n_C));
  return m;
}

// The test. Depth in the sensor's units (1/5000 m), no noise
// otherwise. Measured: the degeneracy-aware step moves along the wall by
// 1.3e-7 m and turns about its normal by 3e-9 rad, and leaves 1.7e-7 m and
// 4.4e-7 rad off the wall; the plain step fits the quantisation there and
// moves 5.0 mm along the wall and 1.4e-3 rad about its normal.
TEST(RobustRegistration, DegeneracyAwareStepOnAWallMovesOnlyAlongTheConstrainedDirections) {
  const WallCase c(0.0, false);
  const ProjectiveIcpResult aware = AlignProjective(c.source_C, c.target_W, c.T_W_V, c.init_T_W_C);
  EXPECT_EQ(aware.degenerate_directions, 3);
  EXPECT_TRUE(aware.converged);
  EXPECT_LT(aware.conditioning, ProjectiveIcpConfig{}.min_eigen_ratio);
  const WallMotion a = Measure(c, aware);
  EXPECT_LT(a.along_m, 1e-6);
  EXPECT_LT(a.twist_rad, 1e-6);
  EXPECT_LT(a.normal_error_m, 1e-5);    // from 2 cm
  EXPECT_LT(a.tilt_error_rad, 1e-5);    // from 1.6 deg

  ProjectiveIcpConfig plain_config;
  plain_config.min_eigen_ratio = 0;
  const ProjectiveIcpResult plain = AlignProjective(c.source_C, c.target_W, c.T_W_V, c.init_T_W_C, plain_config);
  EXPECT_EQ(plain.degenerate_directions, 0);
  const WallMotion p = Measure(c, plain);
  EXPECT_GT(p.along_m, 1e-3);
  EXPECT_GT(p.twist_rad, 1e-4);
  EXPECT_LT(p.normal_error_m, 1e-5);  // off the wall both steps agree
  EXPECT_LT(p.tilt_error_rad, 1e-5);
}

// The same with depth noise (1.5 mm at 1 m, growing as z^2: 6 mm per pixel
// at 2 m) through the tracker's depth filter. Measured: the aware step moves
// 0.18 mm along the wall, the plain step 5.4 cm, chasing the noise.
TEST(RobustRegistration, DegeneracyAwareStepOnANoisyFilteredWallStaysNearTheGuess) {
  const WallCase c(0.0015, true);
  const ProjectiveIcpResult aware = AlignProjective(c.source_C, c.target_W, c.T_W_V, c.init_T_W_C);
  EXPECT_EQ(aware.degenerate_directions, 3);
  const WallMotion a = Measure(c, aware);
  EXPECT_LT(a.along_m, 5e-4);
  EXPECT_LT(a.twist_rad, 1e-4);
  EXPECT_LT(a.normal_error_m, 1e-4);
  EXPECT_LT(a.tilt_error_rad, 1e-4);
  ProjectiveIcpConfig plain_config;
  plain_config.min_eigen_ratio = 0;
  const WallMotion p = Measure(c, AlignProjective(c.source_C, c.target_W, c.T_W_V, c.init_T_W_C, plain_config));
  EXPECT_GT(p.along_m, 0.01);
}

// ------------------------------------------------------------ the tracker

/// Colour + Kinect-like depth (the synth sensor model) of the synthetic
/// office, `width` x 3/4 width, at the given frames of a trajectory.
struct Frames {
  Intrinsics k;
  Trajectory truth;
  std::vector<cv::Mat> depth, color;

  Frames(const std::string& trajectory, int frames, const std::vector<int>& indices, int width = 320)
      : k(SynthIntrinsics(width, width * 3 / 4)) {
    const SynthScene scene = MakeScene("office");
    const Trajectory all = MakeTrajectory(scene, trajectory, frames, 0.0, 30.0);
    std::mt19937_64 rng(7);
    for (int i : indices) {
      const RenderedView view = RenderView(scene, k, all[i].T_W_C);
      truth.push_back(all[i]);
      depth.push_back(SimulateDepth(view, DepthSensorModel{}, k.depth_scale, rng));
      color.push_back(view.color);
    }
  }
};

std::vector<int> Range(int n) {
  std::vector<int> v;
  for (int i = 0; i < n; ++i) v.push_back(i);
  return v;
}

// The test: frame 5 of a walk through the office (30 Hz, 1.5 cm
// and 1 deg a frame) has no valid depth: it fails and keeps the
// constant-velocity prior. The next frame is relocalized against the
// keyframes (frame 0), and every later frame is registered within 1 cm of
// the truth. 640x480: at 320x240 the office's walls give about 20 matches,
// at the feature threshold.
TEST(RobustRegistration, TrackingResumesAfterAFrameWithoutValidDepth) {
  Frames f("walk", 12, Range(12), 640);
  f.depth[5].setTo(0);
  RegistrationConfig config;
  config.initial_T_W_C = f.truth[0].T_W_C;
  Tracker tracker(f.k, config);
  for (int i = 0; i < 12; ++i) {
    const FrameRegistration r = tracker.Track(f.truth[i].timestamp, f.depth[i], std::nullopt, f.color[i]);
    if (i == 5) {
      EXPECT_TRUE(r.fallback);
      EXPECT_EQ(r.valid_depth_pixels, 0);
      continue;
    }
    EXPECT_FALSE(r.fallback) << "frame " << i << ": " << r.failure;
    EXPECT_LT(TranslationError(r.T_W_C, f.truth[i].T_W_C), 0.01) << "frame " << i;
    EXPECT_LT(RotationErrorDeg(r.T_W_C, f.truth[i].T_W_C), 0.3) << "frame " << i;
    if (i == 6) {
      EXPECT_EQ(r.init, "relocalized");
      EXPECT_GE(r.feature_inliers, config.feature.min_inliers);
    }
  }
}

// The spin in 126 frames (2.9 deg each), from seven places along it (every
// heading but the start's, which faces the door and the plain fridge and
// cabinet: see the next test): frames s, s+1, s+2, then s+6 at the time of
// s+3. The constant-velocity prior expects 2.9 deg, the camera turned 11.4:
// the features' guess is taken and the frame registered (measured 0.5-7.0
// mm, at most 0.18 deg, over all 28 frames).
TEST(RobustRegistration, AJumpTheMotionPriorCannotFollowIsRegisteredFromTheFeatures) {
  for (const int s : {16, 31, 47, 63, 79, 94, 110}) {
    const Frames f("spin", 126, {s, s + 1, s + 2, s + 6});
    RegistrationConfig config;
    config.initial_T_W_C = f.truth[0].T_W_C;
    Tracker tracker(f.k, config);
    for (int i = 0; i < 4; ++i) {
      const FrameRegistration r = tracker.Track(i / 30.0, f.depth[i], std::nullopt, f.color[i]);
      const std::string what = "spin frame " + std::to_string(s) + " + " + std::to_string(i == 3 ? 6 : i);
      EXPECT_FALSE(r.fallback) << what << ": " << r.failure;
      EXPECT_LT(TranslationError(r.T_W_C, f.truth[i].T_W_C), 0.01) << what;
      EXPECT_LT(RotationErrorDeg(r.T_W_C, f.truth[i].T_W_C), 0.5) << what;
      if (i == 3) {
        EXPECT_EQ(r.init, "features") << what;
        EXPECT_GE(r.feature_inliers, config.feature.min_inliers) << what;
      }
    }
  }
}

/// The image moved by (du, dv) px.
cv::Mat Shifted(const cv::Mat& image, double du, double dv) {
  const cv::Mat move = (cv::Mat_<double>(2, 3) << 1, 0, du, 0, 1, dv);
  cv::Mat out;
  cv::warpAffine(image, out, move, image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

// --photometric auto in the Tracker: decided by the colour check of the
// first frame with depth and colour (640x480, the spin facing the bookcase;
// one frame at 320x240 has too few depth edges for a verdict). The check
// itself, shifted synthetic colour included, is test_color_registration's.
TEST(RobustRegistration, PhotometricAutoTurnsTheTermOnForRegisteredColourOnly) {
  const Frames f("spin", 63, {47, 48}, 640);
  const auto first_two = [&](double shift_px, PhotometricMode mode) {
    RegistrationConfig config;
    config.photometric = mode;
    auto tracker = std::make_unique<Tracker>(f.k, config);
    EXPECT_FALSE(tracker->photometric_check().has_value());
    for (int i = 0; i < 2; ++i) tracker->Track(i / 30.0, f.depth[i], std::nullopt, Shifted(f.color[i], shift_px, 0));
    return tracker;
  };
  const auto registered = first_two(0, PhotometricMode::kAuto);
  ASSERT_TRUE(registered->photometric_check().has_value());
  EXPECT_TRUE(registered->photometric_check()->registered) << registered->photometric_check()->reason;
  EXPECT_TRUE(registered->photometric());
  const auto moved = first_two(6, PhotometricMode::kAuto);
  ASSERT_TRUE(moved->photometric_check().has_value());
  EXPECT_FALSE(moved->photometric_check()->registered) << moved->photometric_check()->reason;
  EXPECT_FALSE(moved->photometric());
  // on and off are taken as they are.
  const auto on = first_two(6, PhotometricMode::kOn);
  EXPECT_FALSE(on->photometric_check().has_value());
  EXPECT_TRUE(on->photometric());
  const auto off = first_two(0, PhotometricMode::kOff);
  EXPECT_FALSE(off->photometric_check().has_value());
  EXPECT_FALSE(off->photometric());
}

// ------------------------------------------------------------ loop closure

/// Six registered frames 10 cm apart along x of W, unrotated; `failed`
/// rows fell back.
std::vector<FrameRegistration> StraightRows(const std::set<int>& failed = {}) {
  std::vector<FrameRegistration> rows(6);
  for (int i = 0; i < 6; ++i) {
    rows[i].timestamp = 0.1 * i;
    rows[i].T_W_C.translation() = Eigen::Vector3d(0.1 * i, 0.0, 0.0);
    rows[i].fallback = failed.count(i) > 0;
  }
  return rows;
}

LoopEdge LoopFrom0To5(double x_m) {
  LoopEdge loop;
  loop.from = 0, loop.to = 5;
  loop.T_from_to.translation() = Eigen::Vector3d(x_m, 0.0, 0.0);
  loop.inliers = 50;
  return loop;
}

/// Rows at x_m along x of W, unrotated, to 1e-6.
void ExpectAlongX(const std::vector<FrameRegistration>& rows, const std::vector<double>& x_m) {
  ASSERT_EQ(rows.size(), x_m.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_LT((rows[i].T_W_C.translation() - Eigen::Vector3d(x_m[i], 0, 0)).norm(), 1e-6) << "row " << i;
    EXPECT_LT(RotationErrorDeg(rows[i].T_W_C, Eigen::Isometry3d::Identity()) * kDeg, 1e-6) << "row " << i;
  }
}

TEST(RobustRegistration, CloseLoopsWithoutLoopsLeavesTheRowsAlone) {
  const std::vector<FrameRegistration> before = StraightRows({3});
  std::vector<FrameRegistration> rows = before;
  const LoopClosureReport report = CloseLoops(rows, {}, LoopClosureConfig{});
  EXPECT_EQ(report.loops, 0);
  EXPECT_FALSE(report.optimized);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_TRUE(rows[i].T_W_C.matrix() == before[i].T_W_C.matrix()) << "row " << i;
    EXPECT_FALSE(rows[i].optimized) << "row " << i;
  }
  std::vector<FrameRegistration> none;
  EXPECT_FALSE(CloseLoops(none, {}, LoopClosureConfig{}).optimized);
}

// The loop says frame 5 is 47.9 cm from frame 0, the odometry 50 cm: e =
// 2.1 cm. Five odometry edges (sigma 5 mm) and the loop (2 cm) share it in
// proportion to their variances: 25e-6 / 5.25e-4 of e = 1 mm per edge, the
// loop keeps 1.6 cm (0.8 sigma, inside its Huber threshold of 1 sigma).
TEST(RobustRegistration, ALoopEdgeSpreadsItsCorrectionOverTheOdometryAndFrame0StaysFixed) {
  std::vector<FrameRegistration> rows = StraightRows();
  const LoopClosureReport report = CloseLoops(rows, {LoopFrom0To5(0.479)}, LoopClosureConfig{});
  EXPECT_EQ(report.loops, 1);
  EXPECT_TRUE(report.optimized);
  EXPECT_TRUE(report.converged);
  EXPECT_NEAR(report.max_correction_m, 0.005, 1e-6);  // frame 5: 0.5 -> 0.495
  EXPECT_LT(report.final_cost, report.initial_cost);
  ExpectAlongX(rows, {0.0, 0.099, 0.198, 0.297, 0.396, 0.495});
  EXPECT_TRUE(rows[0].T_W_C.matrix() == Eigen::Isometry3d::Identity().matrix());
  EXPECT_FALSE(rows[0].optimized);
  for (int i = 1; i < 6; ++i) EXPECT_TRUE(rows[i].optimized) << "row " << i;
}

// Frame 3 fell back: it hangs on weak edges from frame 2 and to frame 4
// (sigma 1 m), and frame 4 was registered against the model up to frame 2
// (a strong edge 2 -> 4). Four odometry edges and the loop share e = 2 cm:
// 25e-6 / 5e-4 of it = 1 mm per edge, the loop keeps 1.6 cm. Frame 3 keeps
// its place between its neighbours: ((x2 + 0.1) + (x4 - 0.1)) / 2.
TEST(RobustRegistration, AFailedFrameMovesWithItsNeighbours) {
  std::vector<FrameRegistration> rows = StraightRows({3});
  const LoopClosureReport report = CloseLoops(rows, {LoopFrom0To5(0.48)}, LoopClosureConfig{});
  EXPECT_TRUE(report.optimized);
  ExpectAlongX(rows, {0.0, 0.099, 0.198, 0.2975, 0.397, 0.496});
  EXPECT_TRUE(rows[3].fallback);
  EXPECT_TRUE(rows[3].optimized);
}

// ------------------------------------------------------------ end to end

/// The columns of a CSV line.
std::vector<std::string> Columns(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

/// registration.csv as rows of columns, the header first.
std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream in(test::ReadText(path));
  std::string line;
  while (std::getline(in, line)) rows.push_back(Columns(line));
  return rows;
}

int ColumnOf(const std::vector<std::string>& header, const std::string& name) {
  return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin());
}

// The test: the synthetic 360 degree spin (63 frames, 5 Hz) mapped
// with the defaults closes a loop between its last frames and its first
// keyframe and rebuilds the map from the optimized poses; with loop closure
// off it does neither. 640x480: at 320x240 the second frame is registered
// 18 cm off (a known limitation: too few features at 320x240) and no loop is
// found (ATE 3.0 cm). Measured at 640x480: one loop edge, ATE 2.6 mm.
TEST(RobustRegistration, SpinClosesItsLoopAndTheMapIsRebuilt) {
  test::TempDir dir("robust_spin");
  const std::string seq = dir / "spin", on = dir / "on", off = dir / "off";
  std::string err;
  ASSERT_EQ(test::RunSemap("synth " + seq + " --rate 5 -q", nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + on + " --method posts -q", nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + off + " --method posts --loop-closure false -q", nullptr, &err),
            0)
      << err;

  const auto summary = nlohmann::json::parse(test::ReadText(on + "/summary.json"));
  EXPECT_EQ(summary["frames"]["failed_registration"], 0);
  EXPECT_EQ(summary["frames"]["integrated"], 63);
  const auto& loop = summary["poses"]["loop_closure"];
  EXPECT_GE(loop["loops"].get<int>(), 1);
  EXPECT_TRUE(loop["optimized"].get<bool>());
  EXPECT_TRUE(loop["map_rebuilt"].get<bool>());
  EXPECT_TRUE(summary["poses"]["photometric"]["used"].get<bool>()) << summary["poses"]["photometric"]["check"];
  const TrajectoryEvaluation ate =
      EvaluateTrajectory(ReadTumTrajectory(on + "/poses.txt"), ReadTumTrajectory(seq + "/groundtruth.txt"));
  EXPECT_EQ(ate.associated, 63);
  EXPECT_LE(ate.ate.rmse_m, 0.02);

  const auto csv = ReadCsv(on + "/registration.csv");
  ASSERT_EQ(csv.size(), 64u);  // header + 63 frames
  const std::string text = test::ReadText(on + "/registration.csv");
  const std::string header = text.substr(0, text.find('\n'));
  EXPECT_NE(header.find(",failure,init,feature_inliers,degenerate_directions,keyframe,reseeded,loops,optimized"),
            std::string::npos)
      << header;
  const int optimized = ColumnOf(csv[0], "optimized"), loops = ColumnOf(csv[0], "loops");
  int optimized_rows = 0, loop_entries = 0;
  for (size_t i = 1; i < csv.size(); ++i) {
    ASSERT_EQ(csv[i].size(), csv[0].size()) << "row " << i;
    optimized_rows += csv[i][optimized] == "1";
    if (!csv[i][loops].empty()) loop_entries += 1 + std::count(csv[i][loops].begin(), csv[i][loops].end(), ';');
  }
  EXPECT_EQ(optimized_rows, 62);  // all but frame 0
  EXPECT_EQ(loop_entries, loop["loops"].get<int>());

  const auto summary_off = nlohmann::json::parse(test::ReadText(off + "/summary.json"));
  EXPECT_EQ(summary_off["poses"]["loop_closure"]["loops"], 0);
  EXPECT_FALSE(summary_off["poses"]["loop_closure"]["map_rebuilt"].get<bool>());
  const auto csv_off = ReadCsv(off + "/registration.csv");
  for (size_t i = 1; i < csv_off.size(); ++i) {
    EXPECT_EQ(csv_off[i][optimized], "0") << "row " << i;
    EXPECT_EQ(csv_off[i][loops], "") << "row " << i;
  }
}

}  // namespace
}  // namespace semap
