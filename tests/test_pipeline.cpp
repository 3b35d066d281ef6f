// The frame step in-process: hysteresis through Mapper on scripted
// probabilities and hand-built frames, asserting the exact voxel set of each
// label cloud for every crop box and crop rule. Each frame is a 4 x 2 image
// (fx = fy = 2, cx = 1.5, cy = 0.5) whose left half is 1 m away and right half
// 2 m, so its eight points are (-0.75 | -0.25) x +-0.25 at z = 1 and
// (0.5 | 1.5) x +-0.5 at z = 2 in the camera frame, 0.36 m or more apart: one
// voxel each. The crop boxes were checked to clear every other point by 5 cm.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <memory>

#include <nlohmann/json.hpp>

#include "semap/base/error.hpp"
#include "semap/mapping/hysteresis_method.hpp"
#include "semap/mapping/map_output.hpp"
#include "semap/mapping/pipeline.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

Intrinsics TinyCamera() {
  Intrinsics k;
  k.fx = k.fy = 2.0;
  k.cx = 1.5, k.cy = 0.5;
  k.width = 4, k.height = 2;
  k.depth_scale = 1000.0;
  return k;
}

RgbdImage TinyFrame(double timestamp) {
  RgbdImage frame;
  frame.timestamp = timestamp;
  frame.color = cv::Mat(2, 4, CV_8UC3, cv::Scalar(10, 20, 30));
  frame.depth = cv::Mat(2, 4, CV_16UC1);
  for (int v = 0; v < 2; ++v) {
    for (int u = 0; u < 4; ++u) frame.depth.at<uint16_t>(v, u) = u < 2 ? 1000 : 2000;
  }
  return frame;
}

/// The eight points of the tiny frame in the camera frame, pixel order (row-major).
std::vector<Eigen::Vector3d> TinyPoints_C() {
  return {{-0.75, -0.25, 1}, {-0.25, -0.25, 1}, {0.5, -0.5, 2}, {1.5, -0.5, 2},
          {-0.75, 0.25, 1},  {-0.25, 0.25, 1},  {0.5, 0.5, 2},  {1.5, 0.5, 2}};
}

/// Camera poses of the four frames: F0 at the origin, F1 3 m along x, F2
/// turned 30 degrees about y (its oriented box differs from its world box),
/// F3 moved to cover two of F0's far points.
std::vector<Eigen::Isometry3d> Poses_W_C() {
  Eigen::Isometry3d f0 = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d f1 = Eigen::Isometry3d::Identity();
  f1.translation() = Eigen::Vector3d(3, 0, 0);
  Eigen::Isometry3d f2 = Eigen::Isometry3d::Identity();
  f2.linear() = Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  f2.translation() = Eigen::Vector3d(0.6, 0, -0.2);
  Eigen::Isometry3d f3 = Eigen::Isometry3d::Identity();
  f3.translation() = Eigen::Vector3d(0.2, 0.05, 0.4);
  return {f0, f1, f2, f3};
}

/// Point `k` of frame `f` in the world.
Eigen::Vector3f PointOf(int f, int k) { return (Poses_W_C()[f] * TinyPoints_C()[k]).cast<float>(); }

/// Labels "A" and "B" over four frames (th1 0.4, th2 0.25): A opens at F0,
/// stays at F1 and leaves at F2; B opens at F1, stays at F2 and leaves at F3.
std::vector<Eigen::Vector2f> ScriptedProbabilities() {
  return {{0.9f, 0.1f}, {0.8f, 0.6f}, {0.1f, 0.8f}, {0.1f, 0.1f}};
}

struct ScriptedRun {
  std::vector<std::vector<Eigen::Vector3f>> clouds;  ///< per label, sorted
  std::vector<LabelStats> stats;
};

/// The four frames through Mapper; with `cloud_ahead`, each frame is
/// back-projected first (as semap map's decoding stage does with given poses)
/// and integrated from that cloud.
ScriptedRun MapScripted(CropBox crop, CropWhen when, bool cloud_ahead = false) {
  MapConfig config;
  config.voxel_m = 0.01;
  config.hysteresis.crop = crop;
  config.hysteresis.crop_when = when;
  auto method = std::make_unique<HysteresisMethod>(config.hysteresis, std::vector<LabelSummary>{},
                                                   std::vector<std::string>{"A", "B"});
  const HysteresisMethod& hysteresis = *method;
  Mapper mapper(TinyCamera(), config, std::move(method));
  const auto poses = Poses_W_C();
  const auto probabilities = ScriptedProbabilities();
  for (int f = 0; f < 4; ++f) {
    FrameLabels labels;
    labels.probabilities = probabilities[f];
    const RgbdImage frame = TinyFrame(f * 0.1);
    WorldCloud cloud;
    if (cloud_ahead) mapper.BackProjectFrame(frame, poses[f], cloud);
    const FrameReport report = cloud_ahead ? mapper.ProcessFrame(frame, poses[f], cloud, labels)
                                           : mapper.ProcessFrame(frame, poses[f], labels);
    EXPECT_EQ(report.points, 8u);
    EXPECT_EQ(report.voxels, 8u);
  }
  mapper.Finish();
  EXPECT_EQ(mapper.map().size(), 32u);
  ScriptedRun run;
  for (int l = 0; l < 2; ++l) {
    const ColorCloud cloud = mapper.method().label_clouds().Extract(l, mapper.map());
    std::vector<Eigen::Vector3f> points;
    for (const auto& p : cloud.points) points.push_back(p.getVector3fMap());
    run.clouds.push_back(points);
  }
  run.stats = hysteresis.label_stats();
  return run;
}

/// Points (frame, index) as world positions.
std::vector<Eigen::Vector3f> Points(const std::vector<std::pair<int, int>>& which) {
  std::vector<Eigen::Vector3f> points;
  for (auto [f, k] : which) points.push_back(PointOf(f, k));
  return points;
}

/// All eight points of each frame in `frames`, except `except`.
std::vector<std::pair<int, int>> Frames(std::vector<int> frames, std::vector<std::pair<int, int>> except = {}) {
  std::vector<std::pair<int, int>> out;
  for (int f : frames) {
    for (int k = 0; k < 8; ++k) {
      if (std::find(except.begin(), except.end(), std::make_pair(f, k)) == except.end()) out.push_back({f, k});
    }
  }
  return out;
}

/// Every point of `expected` is in `actual` within 0.1 mm, and the sizes agree.
void ExpectSameSet(const std::vector<Eigen::Vector3f>& actual, const std::vector<Eigen::Vector3f>& expected,
                   const std::string& what) {
  ASSERT_EQ(actual.size(), expected.size()) << what;
  for (const Eigen::Vector3f& p : expected) {
    const bool found = std::any_of(actual.begin(), actual.end(),
                                   [&](const Eigen::Vector3f& q) { return (p - q).norm() < 1e-4f; });
    EXPECT_TRUE(found) << what << ": missing (" << p.transpose() << ")";
  }
}

TEST(Pipeline, HysteresisWithoutCropKeepsEveryFrameOfEachCycle) {
  for (CropWhen when : {CropWhen::kExit, CropWhen::kAlways}) {
    const ScriptedRun run = MapScripted(CropBox::kNone, when);
    ExpectSameSet(run.clouds[0], Points(Frames({0, 1})), "A");
    ExpectSameSet(run.clouds[1], Points(Frames({1, 2})), "B");
    EXPECT_EQ(run.stats[0].frames_added, 2);
    EXPECT_EQ(run.stats[1].frames_added, 2);
    EXPECT_EQ(run.stats[0].cycles, 1);
    EXPECT_EQ(run.stats[0].crops, 0);
  }
}

TEST(Pipeline, AxisAlignedCropRemovesWhatTheLeavingFramesWorldBoxHolds) {
  // F2's world box holds F1's four near points (x 2.25 and 2.75, z = 1): A
  // leaves at F2 and loses them. B leaves at F3, whose box holds none of B's.
  ScriptedRun run = MapScripted(CropBox::kAabb, CropWhen::kExit);
  ExpectSameSet(run.clouds[0], Points(Frames({0, 1}, {{1, 0}, {1, 1}, {1, 4}, {1, 5}})), "A, exit");
  ExpectSameSet(run.clouds[1], Points(Frames({1, 2})), "B, exit");
  EXPECT_EQ(run.stats[0].crops, 1);
  EXPECT_EQ(run.stats[1].crops, 1);
  // Algorithm 1 also crops on every frame outside a cycle: at F3, A loses
  // F0's two far points on the +y side, which F3's box holds.
  run = MapScripted(CropBox::kAabb, CropWhen::kAlways);
  ExpectSameSet(run.clouds[0], Points(Frames({0, 1}, {{1, 0}, {1, 1}, {1, 4}, {1, 5}, {0, 6}, {0, 7}})),
                "A, always");
  ExpectSameSet(run.clouds[1], Points(Frames({1, 2})), "B, always");
  EXPECT_EQ(run.stats[0].crops, 2);
}

TEST(Pipeline, OrientedCropUsesTheLeavingFramesCameraBox) {
  // F2's box in its own (turned) camera axes holds only two of the four
  // points its world box holds.
  ScriptedRun run = MapScripted(CropBox::kObb, CropWhen::kExit);
  ExpectSameSet(run.clouds[0], Points(Frames({0, 1}, {{1, 0}, {1, 4}})), "A, exit");
  ExpectSameSet(run.clouds[1], Points(Frames({1, 2})), "B, exit");
  run = MapScripted(CropBox::kObb, CropWhen::kAlways);
  ExpectSameSet(run.clouds[0], Points(Frames({0, 1}, {{1, 0}, {1, 4}, {0, 6}, {0, 7}})), "A, always");
  ExpectSameSet(run.clouds[1], Points(Frames({1, 2})), "B, always");
}

TEST(Pipeline, AFrameBackProjectedAheadGivesTheSameLabelClouds) {
  // The crops depend on the frame's boxes, which come with the cloud.
  for (CropBox crop : {CropBox::kAabb, CropBox::kObb}) {
    for (CropWhen when : {CropWhen::kExit, CropWhen::kAlways}) {
      const ScriptedRun inline_run = MapScripted(crop, when);
      const ScriptedRun ahead = MapScripted(crop, when, true);
      for (int l = 0; l < 2; ++l) {
        ExpectSameSet(ahead.clouds[l], inline_run.clouds[l], "label " + std::to_string(l));
        EXPECT_EQ(ahead.stats[l].crops, inline_run.stats[l].crops);
        EXPECT_EQ(ahead.stats[l].frames_added, inline_run.stats[l].frames_added);
      }
    }
  }
}

TEST(Pipeline, FrameReportCountsPointsAndTimesEachStage) {
  MapConfig config;
  Mapper mapper(TinyCamera(), config,
                std::make_unique<HysteresisMethod>(config.hysteresis, std::vector<LabelSummary>{},
                                                   std::vector<std::string>{"A"}));
  FrameLabels labels;
  labels.probabilities = Eigen::VectorXf::Constant(1, 0.9f);
  const FrameReport report = mapper.ProcessFrame(TinyFrame(0), Eigen::Isometry3d::Identity(), labels);
  EXPECT_EQ(report.points, 8u);
  EXPECT_EQ(report.voxels, 8u);
  EXPECT_GE(report.time.cloud_ms, 0.0);
  EXPECT_GE(report.time.integrate_ms, 0.0);
  EXPECT_GE(report.time.labels_ms, 0.0);
  EXPECT_EQ(mapper.method().label_clouds().PointCount(0), 8u);
}

TEST(Pipeline, NoiseMergeJoinsADeeperViewOfTheSameWall) {
  // Two views from one pose of a wall 3.005 m and 3.025 m away (2 cm apart:
  // within 2 sigma of the depth noise there, 14 mm).
  const auto map_two_views = [](double merge_sigmas) {
    MapConfig config;
    config.noise_merge_sigmas = merge_sigmas;
    Mapper mapper(TinyCamera(), config,
                  std::make_unique<HysteresisMethod>(config.hysteresis, std::vector<LabelSummary>{},
                                                     std::vector<std::string>{"A"}));
    for (const uint16_t depth_mm : {3005, 3025}) {
      RgbdImage frame = TinyFrame(0);
      frame.depth.setTo(depth_mm);
      FrameLabels labels;
      labels.probabilities = Eigen::VectorXf::Constant(1, 0.1f);
      const FrameReport report = mapper.ProcessFrame(frame, Eigen::Isometry3d::Identity(), labels);
      EXPECT_EQ(report.voxels, 8u);
    }
    return mapper.map().size();
  };
  EXPECT_EQ(map_two_views(0), 16u);  // the default: each point into the voxel it falls in
  EXPECT_EQ(map_two_views(2), 8u);
}

TEST(Pipeline, HysteresisRejectsFrameLabelsOfAnotherLabelCount) {
  MapConfig config;
  Mapper mapper(TinyCamera(), config,
                std::make_unique<HysteresisMethod>(config.hysteresis, std::vector<LabelSummary>{},
                                                   std::vector<std::string>{"A", "B"}));
  FrameLabels one;
  one.probabilities = Eigen::VectorXf::Constant(1, 0.9f);
  EXPECT_THROW(mapper.ProcessFrame(TinyFrame(0), Eigen::Isometry3d::Identity(), one), Error);
}

/// A third labeling method, written only against the interface: every voxel
/// any frame touched is "seen".
class SeenMethod final : public LabelingMethod {
 public:
  void AddFrame(const IntegratedFrame& frame, const FrameLabels&, const VoxelMap& map) override {
    clouds_.Add(0, frame.touched, map);
    ++frames_;
  }
  void Finish(const VoxelMap&) override { finished_ = true; }
  const std::vector<std::string>& label_names() const override { return names_; }
  const LabelClouds& label_clouds() const override { return clouds_; }
  void ReplaceLabelClouds(LabelClouds clouds) override { clouds_ = std::move(clouds); }
  void WriteFiles(const OutputDir& out) const override { WriteTextAtomic(out.Path("seen.txt"), "seen\n"); }
  void Summarize(nlohmann::json& summary, nlohmann::json& labels) const override {
    summary["seen"] = {{"frames", frames_}, {"finished", finished_}};
    labels[0]["note"] = "every voxel";
  }
  std::string Describe() const override { return "seen: " + std::to_string(frames_) + " frames"; }

 private:
  std::vector<std::string> names_{"seen"};
  LabelClouds clouds_{1};
  int frames_ = 0;
  bool finished_ = false;
};

TEST(Pipeline, AnyLabelingMethodRunsThroughTheMapperAndTheOutputWriter) {
  MapConfig config;
  config.method = "seen";  // the writer records the name; it branches on nothing
  MapRun run{Mapper(TinyCamera(), config, std::make_unique<SeenMethod>()), MapResult{}};
  const auto poses = Poses_W_C();
  for (int f = 0; f < 4; ++f) {
    run.mapper.ProcessFrame(TinyFrame(f * 0.1), poses[f], FrameLabels{});
    run.result.poses.push_back({f * 0.1, poses[f]});
  }
  run.mapper.Finish();
  run.result.frames_integrated = 4;

  test::TempDir dir("pipeline_method");
  const std::string out_dir = dir / "out";
  {
    OutputDir out(out_dir, OutputRules{"map"});
    WriteMapOutputs(out, run, config, PoseConfig{}, "");
    out.Commit();
  }
  EXPECT_EQ(test::ReadText(out_dir + "/seen.txt"), "seen\n");
  EXPECT_EQ(test::ReadText(out_dir + "/classes.txt"), "seen\n");
  const auto summary = nlohmann::json::parse(test::ReadText(out_dir + "/summary.json"));
  EXPECT_EQ(summary["method"], "seen");
  EXPECT_EQ(summary["seen"]["frames"], 4);
  EXPECT_EQ(summary["seen"]["finished"], true);
  EXPECT_EQ(summary["labels"][0]["points"], 32);
  EXPECT_EQ(summary["labels"][0]["note"], "every voxel");
  EXPECT_EQ(run.mapper.method().Describe(), "seen: 4 frames");
}

}  // namespace
}  // namespace semap
