// CheckColorRegistration: a box drawn in depth and colour (registered, then
// with the colour moved), the synthetic office through the Kinect-like sensor
// model, input errors, and the shared recordings (7-Scenes redkitchen: not
// registered; ICL-NUIM: registered; princeton-box: a few px off).
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include <opencv2/imgproc.hpp>

#include "semap/base/error.hpp"
#include "semap/io/rgbd.hpp"
#include "semap/io/sequence.hpp"
#include "semap/registration/color_registration.hpp"
#include "semap/registration/depth_filter.hpp"
#include "semap/synth/synth.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

constexpr int kWidth = 640, kHeight = 480;

/// A wall at 2 m with a box at 1 m in front (u 200..439, v 150..329), and a
/// grey image of the same: wall 80, box 170, Gaussian texture of `texture`
/// grey levels (sigma).
struct BoxPair {
  cv::Mat depth_m, color;
};

BoxPair MakeBoxPair(uint64_t seed, double texture = 6.0) {
  const cv::Rect box(200, 150, 240, 180);
  BoxPair pair;
  pair.depth_m = cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(2.0f));
  pair.depth_m(box).setTo(1.0f);
  cv::Mat grey(kHeight, kWidth, CV_32FC1, cv::Scalar(80.0f));
  grey(box).setTo(170.0f);
  cv::Mat noise(kHeight, kWidth, CV_32FC1);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, texture);
  grey += noise;
  cv::Mat color8;
  grey.convertTo(color8, CV_8UC1);
  cv::cvtColor(color8, pair.color, cv::COLOR_GRAY2BGR);
  return pair;
}

/// The image moved by (du, dv) px: pixel (u, v) goes to (u + du, v + dv).
cv::Mat Shifted(const cv::Mat& image, double du, double dv) {
  const cv::Mat move = (cv::Mat_<double>(2, 3) << 1, 0, du, 0, 1, dv);
  cv::Mat out;
  cv::warpAffine(image, out, move, image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

struct Frames {
  std::vector<cv::Mat> depth_m, color;
};

Frames BoxFrames(int count, double du = 0.0, double dv = 0.0) {
  Frames frames;
  for (int i = 0; i < count; ++i) {
    const BoxPair pair = MakeBoxPair(i + 1);
    frames.depth_m.push_back(pair.depth_m);
    frames.color.push_back(Shifted(pair.color, du, dv));
  }
  return frames;
}

TEST(ColorRegistration, BoxDrawnInDepthAndColourIsRegistered) {
  const Frames frames = BoxFrames(2);
  const ColorRegistrationCheck check = CheckColorRegistration(frames.depth_m, frames.color);
  EXPECT_TRUE(check.registered) << check.reason;
  EXPECT_EQ(check.best_shift_u_px, 0);
  EXPECT_EQ(check.best_shift_v_px, 0);
  EXPECT_EQ(check.frames_used, 2);
  EXPECT_DOUBLE_EQ(check.score_at_zero, check.best_score);
  EXPECT_GT(check.score_at_zero, 2.0 * check.median_score);
  // The box's two sides and its top and bottom, at half resolution: about
  // 2 x 90 and 2 x 120 px per frame.
  EXPECT_NEAR(check.edge_pixels_u, 2 * 180, 8);
  EXPECT_NEAR(check.edge_pixels_v, 2 * 240, 8);
  EXPECT_NE(check.reason.find("line up"), std::string::npos) << check.reason;

  // Without texture no shift but zero sees any contrast: the median is 0.
  const BoxPair clean = MakeBoxPair(1, 0.0);
  const ColorRegistrationCheck flat =
      CheckColorRegistration({clean.depth_m, clean.depth_m}, {clean.color, clean.color});
  EXPECT_TRUE(flat.registered) << flat.reason;
  EXPECT_EQ(flat.median_score, 0.0);
  EXPECT_EQ(flat.best_shift_u_px, 0);
  EXPECT_EQ(flat.best_shift_v_px, 0);
}

TEST(ColorRegistration, ColourShiftedBy5PxIsNotRegisteredAndTheShiftIsFound) {
  const Frames right = BoxFrames(2, 5.0, 0.0);
  const ColorRegistrationCheck check = CheckColorRegistration(right.depth_m, right.color);
  EXPECT_FALSE(check.registered) << check.reason;
  EXPECT_NEAR(check.best_shift_u_px, 5, 1);
  EXPECT_EQ(check.best_shift_v_px, 0);
  EXPECT_GT(check.best_score, check.score_at_zero);
  EXPECT_NE(check.reason.find("at shift (" + std::to_string(check.best_shift_u_px) + ", 0) px"), std::string::npos)
      << check.reason;

  // The same upwards and to the left.
  const Frames up_left = BoxFrames(2, -6.0, -8.0);
  const ColorRegistrationCheck moved = CheckColorRegistration(up_left.depth_m, up_left.color);
  EXPECT_FALSE(moved.registered);
  EXPECT_NEAR(moved.best_shift_u_px, -6, 1);
  EXPECT_NEAR(moved.best_shift_v_px, -8, 1);
}

TEST(ColorRegistration, OnePixelOffIsStillRegistered) {
  // Within max_offset_px = 1 analysis pixel (2 input pixels).
  const Frames frames = BoxFrames(2, 1.0, -1.0);
  EXPECT_TRUE(CheckColorRegistration(frames.depth_m, frames.color).registered);
}

TEST(ColorRegistration, ShadowsAndSpeckleOfADepthCameraDoNotMatter) {
  // Kinect-like depth: an invalid band left of the box (the projector's
  // shadow on the wall, 12 px) and lone wrong readings on the wall.
  Frames frames = BoxFrames(2);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> u(0, kWidth - 1), v(0, kHeight - 1);
  for (cv::Mat& depth : frames.depth_m) {
    depth(cv::Rect(188, 150, 12, 180)).setTo(0.0f);
    for (int i = 0; i < 300; ++i) {
      const int pu = u(rng), pv = v(rng);
      if (depth.at<float>(pv, pu) > 1.5f) depth.at<float>(pv, pu) = 1.4f;
    }
  }
  const ColorRegistrationCheck check = CheckColorRegistration(frames.depth_m, frames.color);
  EXPECT_TRUE(check.registered) << check.reason;
  EXPECT_EQ(check.best_shift_u_px, 0);
  EXPECT_EQ(check.best_shift_v_px, 0);
  // Speckle dropped (but where it touches the box), the shadowed side kept.
  EXPECT_NEAR(check.edge_pixels_u, 2 * 180, 20);
}

TEST(ColorRegistration, GreyAndColourInputGiveTheSameScores) {
  const Frames frames = BoxFrames(1);
  cv::Mat grey;
  cv::cvtColor(frames.color[0], grey, cv::COLOR_BGR2GRAY);
  const ColorRegistrationCheck bgr = CheckColorRegistration(frames.depth_m, frames.color);
  const ColorRegistrationCheck mono = CheckColorRegistration(frames.depth_m, {grey});
  EXPECT_EQ(mono.registered, bgr.registered);
  EXPECT_DOUBLE_EQ(mono.score_at_zero, bgr.score_at_zero);
  EXPECT_DOUBLE_EQ(mono.median_score, bgr.median_score);
}

TEST(ColorRegistration, EmptyInputOrNoDepthEdgesGiveNoVerdict) {
  const ColorRegistrationCheck none = CheckColorRegistration({}, {});
  EXPECT_FALSE(none.registered);
  EXPECT_EQ(none.frames_used, 0);
  EXPECT_FALSE(none.reason.empty());

  const ColorRegistrationCheck empty_pair = CheckColorRegistration({cv::Mat()}, {cv::Mat()});
  EXPECT_FALSE(empty_pair.registered);
  EXPECT_EQ(empty_pair.frames_used, 0);
  EXPECT_NE(empty_pair.reason.find("not checked"), std::string::npos) << empty_pair.reason;

  // A flat wall: colour edges but no depth edge.
  Frames flat = BoxFrames(1);
  flat.depth_m[0].setTo(2.0f);
  const ColorRegistrationCheck wall = CheckColorRegistration(flat.depth_m, flat.color);
  EXPECT_FALSE(wall.registered);
  EXPECT_EQ(wall.edge_pixels_u + wall.edge_pixels_v, 0);
  EXPECT_NE(wall.reason.find("not checked"), std::string::npos) << wall.reason;

  // No depth at all, and a flat colour image.
  const cv::Mat invalid = cv::Mat::zeros(kHeight, kWidth, CV_32FC1);
  const cv::Mat uniform(kHeight, kWidth, CV_8UC1, cv::Scalar(90));
  EXPECT_FALSE(CheckColorRegistration({invalid}, {uniform}).registered);
  EXPECT_FALSE(CheckColorRegistration({BoxFrames(1).depth_m[0]}, {uniform}).registered);
}

TEST(ColorRegistration, MismatchedInputThrows) {
  const Frames frames = BoxFrames(1);
  cv::Mat half;
  cv::resize(frames.color[0], half, cv::Size(kWidth / 2, kHeight / 2));
  EXPECT_THROW(CheckColorRegistration(frames.depth_m, {half}), Error);
  EXPECT_THROW(CheckColorRegistration(frames.depth_m, {}), Error);
  EXPECT_THROW(CheckColorRegistration({frames.depth_m[0], frames.depth_m[0]}, frames.color), Error);
  EXPECT_THROW(CheckColorRegistration({cv::Mat()}, frames.color), Error);
  cv::Mat depth_mm;
  frames.depth_m[0].convertTo(depth_mm, CV_16UC1, 1000.0);
  EXPECT_THROW(CheckColorRegistration({depth_mm}, frames.color), Error);
  cv::Mat color_float;
  frames.color[0].convertTo(color_float, CV_32FC3);
  EXPECT_THROW(CheckColorRegistration(frames.depth_m, {color_float}), Error);
}

TEST(ColorRegistration, InvalidConfigThrowsUsageErrorNamingTheFlag) {
  const Frames frames = BoxFrames(1);
  const auto flag_of = [&](const ColorRegistrationConfig& config) {
    try {
      CheckColorRegistration(frames.depth_m, frames.color, config);
    } catch (const UsageError& e) {
      return e.field();
    }
    return std::string("no error");
  };
  ColorRegistrationConfig c;
  c.max_shift_px = 0;
  EXPECT_EQ(flag_of(c), "--color-check-max-shift");
  c = {};
  c.depth_jump_ratio = 0.0;
  EXPECT_EQ(flag_of(c), "--color-check-depth-jump");
  c = {};
  c.max_offset_px = 20;
  EXPECT_EQ(flag_of(c), "--color-check-max-offset");
  EXPECT_NO_THROW(Validate(ColorRegistrationConfig{}));
}

/// Frames 0, 12, .. 48 of the synthetic office spin through the Kinect-like
/// sensor model (holes behind occlusion edges, noise, quantisation).
Frames SynthOffice() {
  const SynthScene scene = MakeScene("office");
  const Trajectory spin = MakeTrajectory(scene, "spin", 63);
  const Intrinsics k = SynthIntrinsics(kWidth, kHeight);
  std::mt19937_64 rng(1);
  Frames frames;
  for (int i = 0; i <= 48; i += 12) {
    const RenderedView view = RenderView(scene, k, spin[i].T_W_C);
    const cv::Mat raw = SimulateDepth(view, DepthSensorModel{}, k.depth_scale, rng);
    frames.depth_m.push_back(DepthToMetres(raw, k.depth_scale, 0.1, 10.0));
    frames.color.push_back(view.color);
  }
  return frames;
}

TEST(ColorRegistration, SyntheticOfficeIsRegisteredAndNotOnceItsColourMoves) {
  Frames frames = SynthOffice();
  const ColorRegistrationCheck check = CheckColorRegistration(frames.depth_m, frames.color);
  EXPECT_TRUE(check.registered) << check.reason;
  EXPECT_EQ(check.best_shift_u_px, 0);
  EXPECT_EQ(check.best_shift_v_px, 0);
  EXPECT_EQ(check.frames_used, 5);

  for (cv::Mat& color : frames.color) color = Shifted(color, 6.0, 0.0);
  const ColorRegistrationCheck moved = CheckColorRegistration(frames.depth_m, frames.color);
  EXPECT_FALSE(moved.registered) << moved.reason;
  EXPECT_NEAR(moved.best_shift_u_px, 6, 1);
  EXPECT_NEAR(moved.best_shift_v_px, 0, 1);
}

/// Frames 0, 10, .. 40 of a shared recording, or nothing (the test skips).
Frames SharedFrames(const std::string& name) {
  const std::string shared = test::SharedDir();
  const std::string dir = shared + "/data/" + name;
  if (shared.empty() || !std::filesystem::exists(dir + "/rgb.txt")) return {};
  const Sequence sequence = OpenSequence(dir);
  Frames frames;
  for (int i = 0; i <= 40 && i < static_cast<int>(sequence.frames.size()); i += 10) {
    const RgbdImage image = LoadRgbd(sequence.frames[i], sequence.intrinsics);
    // 7-Scenes writes 65535 for no reading: beyond 10 m, dropped.
    frames.depth_m.push_back(DepthToMetres(image.depth, sequence.intrinsics.depth_scale, 0.1, 10.0));
    frames.color.push_back(image.color);
  }
  return frames;
}

TEST(ColorRegistration, SevenScenesRedkitchenIsNotRegistered) {
  const Frames frames = SharedFrames("redkitchen");
  if (frames.depth_m.empty()) GTEST_SKIP() << "../shared/data/redkitchen not available";
  const ColorRegistrationCheck check = CheckColorRegistration(frames.depth_m, frames.color);
  EXPECT_FALSE(check.registered) << check.reason;
  // Colour from a second camera (fx 525 against depth's 585, 2.5 cm aside):
  // no shift fits the whole image, and zero shift is no better than chance.
  EXPECT_LT(check.score_at_zero, 1.2 * check.median_score) << check.reason;
  EXPECT_GT(std::max(std::abs(check.best_shift_u_px), std::abs(check.best_shift_v_px)), 2);
}

TEST(ColorRegistration, IclNuimLivingRoomIsRegistered) {
  const Frames frames = SharedFrames("icl-livingroom");
  if (frames.depth_m.empty()) GTEST_SKIP() << "../shared/data/icl-livingroom not available";
  const ColorRegistrationCheck check = CheckColorRegistration(frames.depth_m, frames.color);
  EXPECT_TRUE(check.registered) << check.reason;
  EXPECT_EQ(check.best_shift_u_px, 0);
  EXPECT_EQ(check.best_shift_v_px, 0);
  EXPECT_GT(check.score_at_zero, 2.5 * check.median_score);
}

TEST(ColorRegistration, PrincetonBoxIsSomePixelsOff) {
  // RealSense depth reprojected into the colour camera (the grid of 1 px
  // holes of a forward warp, one set of intrinsics), yet colour edges lie
  // 4-10 px right of and above the depth edges in every frame: close (zero
  // shift is well above chance) but not pixel-registered.
  const Frames frames = SharedFrames("princeton-box");
  if (frames.depth_m.empty()) GTEST_SKIP() << "../shared/data/princeton-box not available";
  const ColorRegistrationCheck check = CheckColorRegistration(frames.depth_m, frames.color);
  EXPECT_FALSE(check.registered) << check.reason;
  EXPECT_GE(check.best_shift_u_px, 4) << check.reason;
  EXPECT_LE(check.best_shift_v_px, 0) << check.reason;
  EXPECT_GT(check.score_at_zero, 1.2 * check.median_score) << check.reason;
}

}  // namespace
}  // namespace semap
