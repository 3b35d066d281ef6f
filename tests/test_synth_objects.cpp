// Object instances of the synthetic scenes: the multi-instance scenes hold
// the instances they are defined with, their cameras keep clear of the
// furniture, a 5 Hz walk sees every instance, and gt_objects.json describes
// what was seen (a lone box's AABB is the box within a voxel).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "semap/io/cloud_file.hpp"
#include "semap/io/object_records.hpp"
#include "semap/synth/synth.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

using Counts = std::map<std::string, int>;

Counts InstancesPerLabel(const SynthScene& scene) {
  Counts counts;
  for (const SynthObject& o : scene.objects) ++counts[scene.classes[o.label]];
  return counts;
}

const std::map<std::string, Counts>& MultiInstanceScenes() {
  static const std::map<std::string, Counts> scenes = {
      {"open-office",
       {{"desk", 8}, {"chair", 12}, {"monitor", 8}, {"trash can", 4}, {"bookcase", 3}, {"table", 2},
        {"file cabinet", 2}, {"door", 1}, {"refrigerator", 1}, {"microwave", 1}}},
      {"classroom",
       {{"desk", 9}, {"chair", 15}, {"monitor", 3}, {"trash can", 3}, {"bookcase", 3}, {"file cabinet", 1},
        {"door", 1}}}};
  return scenes;
}

/// The axis-aligned box around every shape of object `o` [m].
Eigen::AlignedBox3d ObjectBounds(const SynthScene& scene, int o) {
  Eigen::AlignedBox3d box;
  for (const Shape& s : scene.shapes) {
    if (s.object != o) continue;
    const Eigen::AngleAxisd R(s.yaw_rad, Eigen::Vector3d::UnitZ());
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local((corner & 1) ? s.half_m.x() : -s.half_m.x(),
                                  (corner & 2) ? s.half_m.y() : -s.half_m.y(),
                                  (corner & 4) ? s.half_m.z() : -s.half_m.z());
      box.extend(s.center_W + R * local);
    }
  }
  return box;
}

/// Distance from p_W to a shape, the cylinder taken as its bounding box [m].
double DistanceToShape(const Shape& s, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d q = Eigen::AngleAxisd(-s.yaw_rad, Eigen::Vector3d::UnitZ()) * (p_W - s.center_W);
  return (q.cwiseAbs() - s.half_m).cwiseMax(0.0).norm();
}

TEST(SynthObjects, ScenesHoldTheirInstancesPerLabel) {
  for (const auto& [name, expected] : MultiInstanceScenes()) {
    const SynthScene scene = MakeScene(name);
    EXPECT_EQ(InstancesPerLabel(scene), expected) << name;
    // Every instance has shapes (a desk is a top and legs, a chair a seat, a back and a base).
    for (size_t o = 0; o < scene.objects.size(); ++o) {
      int shapes = 0;
      for (const Shape& s : scene.shapes) shapes += s.object == static_cast<int>(o);
      EXPECT_GE(shapes, 2) << name << " " << scene.objects[o].name;
    }
  }
  // The scenes before them keep one or two instances per label.
  EXPECT_EQ(InstancesPerLabel(MakeScene("office"))["chair"], 1);
  EXPECT_EQ(InstancesPerLabel(MakeScene("kitchen"))["chair"], 2);
}

TEST(SynthObjects, CamerasKeepClearOfTheFurniture) {
  for (const std::string& name : SceneNames()) {
    const SynthScene scene = MakeScene(name);
    for (const auto& [kind, frames, rate_hz] :
         {std::tuple{"spin", 63, 30.0}, std::tuple{"walk", 300, 30.0}, std::tuple{"walk", 90, 5.0}}) {
      double nearest = 1e9;
      for (const StampedPose& pose : MakeTrajectory(scene, kind, frames, 0.0, rate_hz)) {
        for (const Shape& s : scene.shapes) {
          if (s.object >= 0) nearest = std::min(nearest, DistanceToShape(s, pose.T_W_C.translation()));
        }
      }
      EXPECT_GT(nearest, 0.4) << name << " " << kind << " at " << rate_hz << " Hz";  // the sensor's min range
    }
  }
}

class SynthObjectsWalk : public ::testing::TestWithParam<std::string> {};

TEST_P(SynthObjectsWalk, FiveHertzWalkSeesEveryInstance) {
  const std::string name = GetParam();
  test::TempDir dir("synth_objects_" + name);
  SynthConfig config;
  config.scene = name;
  config.trajectory = "walk";
  config.frames = 90;
  config.rate_hz = 5.0;
  config.width = 320;
  config.height = 240;
  const SynthReport report = WriteSynthSequence(dir.path().string(), config);
  const SynthScene scene = MakeScene(name);
  const GroundTruthObjects gt = ReadGroundTruthObjectsJson(dir / "gt_objects.json");
  EXPECT_DOUBLE_EQ(gt.voxel_m, config.gt_voxel_m);
  ASSERT_EQ(gt.objects.size(), scene.objects.size());
  EXPECT_EQ(report.gt_objects, scene.objects.size());
  Counts seen;
  size_t voxels = 0;
  for (size_t i = 0; i < gt.objects.size(); ++i) {
    const GroundTruthObject& o = gt.objects[i];
    ASSERT_EQ(o.id, static_cast<int>(i) + 1);  // every instance id, in order
    const SynthObject& defined = scene.objects[i];
    EXPECT_EQ(o.label, scene.classes[defined.label]);
    EXPECT_EQ(o.name, defined.name);
    ++seen[o.label];
    EXPECT_GE(o.voxels, 500u) << o.name;  // measured: 736 .. 60k at 320x240
    voxels += o.voxels;
    EXPECT_TRUE((o.centroid_W.array() >= o.aabb_min_W.array()).all() &&
                (o.centroid_W.array() <= o.aabb_max_W.array()).all()) << o.name;
    // The observed points lie on the instance's shapes.
    const Eigen::AlignedBox3d bounds = ObjectBounds(scene, static_cast<int>(i));
    const double v = gt.voxel_m;
    EXPECT_TRUE((o.aabb_min_W.array() >= bounds.min().array() - v).all()) << o.name;
    EXPECT_TRUE((o.aabb_max_W.array() <= bounds.max().array() + v).all()) << o.name;
  }
  EXPECT_EQ(seen, MultiInstanceScenes().at(name));
  // Every labeled voxel of gt_labels.pcd belongs to exactly one instance.
  pcl::PointCloud<pcl::PointXYZL> cloud;
  LoadCloud(dir / "gt_labels.pcd", cloud);
  size_t labeled = 0;
  for (const pcl::PointXYZL& p : cloud) labeled += p.label > 0;
  EXPECT_EQ(voxels, labeled);
}

INSTANTIATE_TEST_SUITE_P(Scenes, SynthObjectsWalk, ::testing::Values("open-office", "classroom"),
                         [](const auto& info) { return info.param == "open-office" ? "OpenOffice" : "Classroom"; });

TEST(SynthObjects, ALoneBoxAabbIsItsShapeWithinAVoxel) {
  SynthScene scene = MakeEmptyRoom(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(5, 5, 2.5)));
  scene.classes = {"background", "file cabinet"};
  scene.objects = {{"file cabinet 1", 1}};
  Shape box;
  // On the floor, 0.805 m high; its faces off the voxel boundaries (a face
  // on one would split its points between two layers of voxels).
  box.center_W = Eigen::Vector3d(2.505, 2.505, 0.4025);
  box.half_m = Eigen::Vector3d(0.3, 0.2, 0.4025);
  box.object = 0;
  box.pattern = Pattern::kChecker;
  scene.shapes = {box};
  const Intrinsics k = SynthIntrinsics(640, 480);
  GroundTruthSurface surface(0.01);
  std::mt19937_64 rng(1);
  // From the four diagonals, 1.6 m away and 1.5 m high, looking at the box.
  for (int i = 0; i < 4; ++i) {
    const double yaw = (45.0 + 90.0 * i) * M_PI / 180.0;
    const Eigen::Vector3d eye = box.center_W - 1.6 * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0) +
                                Eigen::Vector3d(0, 0, 1.1);
    const Eigen::Isometry3d T_W_C = LookPose(eye, yaw, -30.0 * M_PI / 180.0);
    const RenderedView view = RenderView(scene, k, T_W_C);
    const cv::Mat depth = SimulateDepth(view, DepthSensorModel{}, k.depth_scale, rng);
    surface.Add(view, LabelImage(scene, view), ObjectImage(scene, view), depth, k, T_W_C);
  }
  const GroundTruthObjects gt = ObservedObjects(scene, surface);
  ASSERT_EQ(gt.objects.size(), 1u);
  const GroundTruthObject& o = gt.objects[0];
  EXPECT_EQ(o.id, 1);
  EXPECT_EQ(o.label, "file cabinet");
  const Eigen::Vector3d lo = box.center_W - box.half_m, hi = box.center_W + box.half_m;
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(o.aabb_min_W[a], lo[a], 0.01) << a;
    EXPECT_NEAR(o.aabb_max_W[a], hi[a], 0.01) << a;
  }
  // Four sides (0.6 or 0.4 x 0.8 m) and the top (0.6 x 0.4 m) at 1 cm.
  EXPECT_NEAR(static_cast<double>(o.voxels), 2 * 4830 + 2 * 3220 + 2400, 0.05 * 18500);
  // The centroid lies above the box's centre: the top is seen, the bottom is not.
  EXPECT_NEAR(o.centroid_W.x(), 2.505, 0.01);
  EXPECT_NEAR(o.centroid_W.y(), 2.505, 0.01);
  EXPECT_GT(o.centroid_W.z(), 0.45);
  // Background voxels (walls, floor) belong to no instance.
  size_t background = 0;
  for (int object : surface.objects()) background += object < 0;
  EXPECT_EQ(background + o.voxels, surface.cloud().size());
  EXPECT_TRUE(ObservedObjects(scene, GroundTruthSurface(0.01)).objects.empty());
}

}  // namespace
}  // namespace semap
