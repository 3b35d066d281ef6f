#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "semap/io/detections.hpp"
#include "semap/base/error.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/io/sequence.hpp"
#include "semap/synth/synth.hpp"
#include "semap/io/trajectory.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// Room [0, 4] x [0, 3] x [0, 2.5]; camera at (1, 1.5, 1.2) looking along +x,
// so the far wall x = 4 is perpendicular to the optical axis at 3 m.
const Eigen::AlignedBox3d kRoom(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 3, 2.5));
const Eigen::Vector3d kEye(1.0, 1.5, 1.2);

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string item;
  while (std::getline(s, item, sep)) out.push_back(item);
  return out;
}

TEST(SynthRender, WallAndFloorDepthAreAnalytic) {
  const SynthScene scene = MakeEmptyRoom(kRoom);
  const Intrinsics k = SynthIntrinsics(160, 120);
  EXPECT_DOUBLE_EQ(k.fx, 131.25);
  EXPECT_DOUBLE_EQ(k.cx, 79.5);
  const RenderedView view = RenderView(scene, k, LookPose(kEye, 0.0));
  // Every pixel that sees the far wall has depth 3 m (plane normal to z_C).
  EXPECT_NEAR(view.depth_m.at<float>(60, 80), 3.0f, 1e-4);
  EXPECT_NEAR(view.depth_m.at<float>(40, 100), 3.0f, 1e-4);
  EXPECT_EQ(view.shape.at<uint16_t>(60, 80), 0);
  EXPECT_NEAR(view.incidence.at<float>(60, 79), 1.0f, 0.01f);
  // Floor below the camera: depth = height / ((v - cy) / fy) = 1.2 / (55.5 / 131.25).
  EXPECT_NEAR(view.depth_m.at<float>(115, 80), 1.2 * 131.25 / 55.5, 1e-4);
}

TEST(SynthRender, BoxAndCylinderFrontFaces) {
  SynthScene scene = MakeEmptyRoom(kRoom);
  scene.classes = {"background", "monitor", "trash can"};
  scene.objects = {{"monitor 1", 1}, {"trash can 1", 2}};
  // A cylinder on the optical axis, its nearest point at x = 2.4.
  Shape cylinder;
  cylinder.kind = ShapeKind::kCylinder;
  cylinder.center_W = Eigen::Vector3d(2.5, 1.5, 1.2);
  cylinder.half_m = Eigen::Vector3d(0.1, 0.1, 0.3);
  cylinder.object = 1;
  // A box to the right (world -y is image right): front face x = 2.75,
  // perpendicular to the optical axis, spanning u = cx + fx [0.4, 0.8] / 1.75.
  Shape box;
  box.center_W = Eigen::Vector3d(3.0, 0.9, 1.2);
  box.half_m = Eigen::Vector3d(0.25, 0.2, 0.2);
  box.object = 0;
  scene.shapes = {box, cylinder};
  const Intrinsics k = SynthIntrinsics(160, 120);
  const RenderedView view = RenderView(scene, k, LookPose(kEye, 0.0), 1);
  EXPECT_NEAR(view.depth_m.at<float>(60, 80), 1.4f, 1e-3);
  EXPECT_EQ(view.shape.at<uint16_t>(60, 80), 2);
  EXPECT_EQ(ObjectImage(scene, view).at<int>(60, 80), 1);
  EXPECT_EQ(LabelImage(scene, view).at<int>(60, 80), 2);
  for (int u : {112, 124, 137}) {
    EXPECT_NEAR(view.depth_m.at<float>(60, u), 1.75f, 1e-4) << u;
    EXPECT_EQ(LabelImage(scene, view).at<int>(60, u), 1) << u;
  }
  EXPECT_EQ(LabelImage(scene, view).at<int>(60, 142), 0);  // wall beyond the box
  // Same render with two threads.
  const RenderedView twice = RenderView(scene, k, LookPose(kEye, 0.0), 2);
  EXPECT_EQ(cv::norm(view.depth_m, twice.depth_m, cv::NORM_INF), 0.0);
}

TEST(SynthSensor, DepthNoiseHolesAndRange) {
  const SynthScene scene = MakeEmptyRoom(kRoom);
  const Intrinsics k = SynthIntrinsics(160, 120);
  const RenderedView view = RenderView(scene, k, LookPose(kEye, 0.0));
  const DepthSensorModel model;
  std::mt19937_64 rng(5);
  const cv::Mat depth = SimulateDepth(view, model, k.depth_scale, rng);
  ASSERT_EQ(depth.type(), CV_16UC1);
  // Central 20x20 patch on the far wall: sigma(3 m) = 0.0012 + 0.0019 * 2.6^2
  // = 0.0140 m, disparity step at 3 m = 9 / 43.5 / 8 = 0.026 m.
  double sum = 0.0;
  int valid = 0;
  for (int v = 50; v < 70; ++v) {
    for (int u = 70; u < 90; ++u) {
      const uint16_t d = depth.at<uint16_t>(v, u);
      if (d == 0) continue;
      const double z = d / k.depth_scale;
      EXPECT_NEAR(z, 3.0, 5 * 0.014 + 0.026);
      sum += z;
      ++valid;
    }
  }
  EXPECT_GT(valid, 0.9 * 400);
  EXPECT_NEAR(sum / valid, 3.0, 0.02);
  // Noise is present: not every reading equals the true depth.
  EXPECT_GT(cv::countNonZero(depth != static_cast<uint16_t>(3.0 * k.depth_scale)), 0);
  // Beyond the range limit there is no reading.
  DepthSensorModel short_range;
  short_range.max_range_m = 2.0;
  const cv::Mat near_only = SimulateDepth(view, short_range, k.depth_scale, rng);
  EXPECT_EQ(near_only.at<uint16_t>(60, 80), 0);
  // The floor seen from 0.1 m height at row 70 (yn = 0.08, depth 1.25 m) is
  // at a grazing angle and gives no reading.
  const RenderedView low = RenderView(scene, k, LookPose(Eigen::Vector3d(1.0, 1.5, 0.1), 0.0));
  EXPECT_NEAR(low.depth_m.at<float>(70, 80), 0.1 * 131.25 / 10.5, 1e-4);
  EXPECT_LT(low.incidence.at<float>(70, 80), model.grazing_cos);
  EXPECT_EQ(SimulateDepth(low, model, k.depth_scale, rng).at<uint16_t>(70, 80), 0);
  DepthSensorModel bad;
  bad.dropout = 2.0;
  EXPECT_THROW(Validate(bad), UsageError);
}

TEST(SynthTrajectory, SpinTurnsOnceWalkIsHandheld) {
  const SynthScene scene = MakeScene("office");
  const Trajectory spin = MakeTrajectory(scene, "spin", 63);
  ASSERT_EQ(spin.size(), 63u);
  EXPECT_DOUBLE_EQ(spin[0].timestamp, 1000.0);
  EXPECT_NEAR(spin[1].timestamp - spin[0].timestamp, 1.0 / 30.0, 1e-12);
  double turned = 0.0;
  for (size_t i = 0; i < spin.size(); ++i) {
    const Eigen::Vector3d p = spin[i].T_W_C.translation();
    EXPECT_GE(p.z(), 1.2);
    EXPECT_LE(p.z(), 1.5);
    EXPECT_LT((p - scene.spin_center_W).head<2>().norm(), 0.1);
    if (i == 0) continue;
    const Eigen::Vector3d a = spin[i - 1].T_W_C.linear().col(2), b = spin[i].T_W_C.linear().col(2);
    turned += std::atan2(a.x() * b.y() - a.y() * b.x(), a.x() * b.x() + a.y() * b.y());
  }
  EXPECT_NEAR(turned, 2 * kPi * 62 / 63, 0.02);

  const Trajectory walk = MakeTrajectory(scene, "walk", DefaultFrames("walk"));
  ASSERT_EQ(walk.size(), 300u);
  for (size_t i = 1; i < walk.size(); ++i) {
    const double dt = walk[i].timestamp - walk[i - 1].timestamp;
    const Eigen::Isometry3d delta = walk[i - 1].T_W_C.inverse() * walk[i].T_W_C;
    EXPECT_LE(delta.translation().norm() / dt, 0.5);
    EXPECT_LE(Eigen::AngleAxisd(delta.linear()).angle() / dt, 30.0 * kPi / 180.0);
    EXPECT_TRUE(scene.room_W.contains(walk[i].T_W_C.translation()));
  }
  EXPECT_THROW(MakeTrajectory(scene, "fly", 10), UsageError);
  EXPECT_THROW(MakeTrajectory(scene, "spin", 0), UsageError);
}

/// Smallest / largest eigenvalue of the translational part of the
/// point-to-plane ICP information matrix, sum of n n^T over the surface
/// normals of a view (normals from neighbouring back-projected pixels).
double TranslationConditioning(const RenderedView& view, const Intrinsics& k) {
  const auto point = [&](int v, int u) {
    const float z = view.depth_m.at<float>(v, u);
    return Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
  };
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  for (int v = 0; v + 1 < view.depth_m.rows; v += 2) {
    for (int u = 0; u + 1 < view.depth_m.cols; u += 2) {
      const Eigen::Vector3d p = point(v, u), du = point(v, u + 1) - p, dv = point(v + 1, u) - p;
      if (du.norm() > 0.05 || dv.norm() > 0.05) continue;  // depth edge
      const Eigen::Vector3d n = du.cross(dv).normalized();
      info += n * n.transpose();
    }
  }
  const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(info).eigenvalues();
  return eig(0) / eig(2);
}

TEST(SynthScene, EveryViewConstrainsPointToPlaneTranslation) {
  // A single plane (or parallel planes) leaves a translation unconstrained:
  // ratio 0. Require all three directions in every 5th frame of each path
  const Intrinsics k = SynthIntrinsics(160, 120);
  // A lone wall 0.5 m ahead fills the view: degenerate.
  const SynthScene empty = MakeEmptyRoom(kRoom);
  EXPECT_LT(TranslationConditioning(RenderView(empty, k, LookPose(Eigen::Vector3d(3.5, 1.5, 1.2), 0.0)), k), 1e-3);
  for (const std::string& name : SceneNames()) {
    const SynthScene scene = MakeScene(name);
    for (const char* kind : {"spin", "walk"}) {
      const Trajectory path = MakeTrajectory(scene, kind, DefaultFrames(kind));
      double worst = 1.0;
      for (size_t i = 0; i < path.size(); i += 5) {
        worst = std::min(worst, TranslationConditioning(RenderView(scene, k, path[i].T_W_C), k));
      }
      EXPECT_GT(worst, 0.01) << name << " " << kind;  // measured: 0.011 .. 0.026
    }
  }
}

TEST(SynthScene, NamedScenesHaveTheObjectClasses) {
  EXPECT_THROW(MakeScene("castle"), UsageError);
  for (const std::string& name : SceneNames()) {
    const SynthScene scene = MakeScene(name);
    EXPECT_EQ(scene.classes[0], "background");
    for (const char* c : {"desk", "monitor", "file cabinet", "door", "chair", "trash can", "bookcase"}) {
      EXPECT_NE(std::find(scene.classes.begin(), scene.classes.end(), c), scene.classes.end()) << name << c;
    }
    if (name == "classroom") continue;  // no kitchen things in the classroom
    for (const char* c : {"microwave", "refrigerator"}) {
      EXPECT_NE(std::find(scene.classes.begin(), scene.classes.end(), c), scene.classes.end()) << name << c;
    }
    for (const Shape& s : scene.shapes) {
      EXPECT_LT(s.object, static_cast<int>(scene.objects.size()));
      EXPECT_TRUE(scene.room_W.contains(s.center_W)) << name;
    }
    EXPECT_GE(ClassifierLabels(scene).size(), 100u);
  }
}

TEST(SynthClassifier, FollowsVisibilityAndConfusesLookAlikes) {
  const SynthScene scene = MakeScene("office");
  const std::vector<std::string> labels = ClassifierLabels(scene);
  const auto index = [&](const std::string& name) {
    return std::find(labels.begin(), labels.end(), name) - labels.begin();
  };
  const auto class_index = [&](const std::string& name) {
    return std::find(scene.classes.begin(), scene.classes.end(), name) - scene.classes.begin();
  };
  ClassVisibility vis;
  vis.pixels.assign(scene.classes.size(), 0);
  vis.centrality.assign(scene.classes.size(), 0.0);
  vis.pixels[0] = 600;
  vis.pixels[class_index("door")] = 400;
  vis.centrality[class_index("door")] = 0.9;
  const std::vector<double> bias = DistractorBias(scene, 1);
  std::mt19937_64 rng(3);
  const std::vector<double> p = SimulateClassifier(scene, vis, bias, ClassifierModel{}, rng);
  ASSERT_EQ(p.size(), labels.size());
  double sum = 0.0;
  for (double x : p) {
    ASSERT_TRUE(std::isfinite(x));
    ASSERT_GE(x, 0.0);
    sum += x;
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_EQ(std::max_element(p.begin(), p.end()) - p.begin(), index("door"));
  // The look-alike gets far more than an unrelated class.
  EXPECT_GT(p[index("file cabinet")], 5 * p[index("sofa")]);
  // Same for monitor -> microwave; and nothing visible gives a flat output.
  vis.pixels[class_index("door")] = 0;
  vis.pixels[class_index("monitor")] = 100;
  vis.centrality[class_index("monitor")] = 0.9;
  const std::vector<double> q = SimulateClassifier(scene, vis, bias, ClassifierModel{}, rng);
  EXPECT_EQ(std::max_element(q.begin(), q.end()) - q.begin(), index("monitor"));
  EXPECT_GT(q[index("microwave")], 5 * q[index("sofa")]);
  vis.pixels[class_index("monitor")] = 0;
  const std::vector<double> flat = SimulateClassifier(scene, vis, bias, ClassifierModel{}, rng);
  EXPECT_LT(*std::max_element(flat.begin(), flat.end()), 0.2);
}

TEST(SynthDetector, BoxesMissesSwapsAndFalsePositives) {
  // Object 0 (a door) covers columns 40..99, rows 20..99 of a 160x120 image.
  SynthScene scene = MakeScene("office");
  const int door = static_cast<int>(std::find_if(scene.objects.begin(), scene.objects.end(),
                                                 [&](const SynthObject& o) { return scene.classes[o.label] == "door"; }) -
                                    scene.objects.begin());
  cv::Mat objects(120, 160, CV_32SC1, cv::Scalar(-1));
  objects(cv::Rect(40, 20, 60, 80)).setTo(door);
  std::mt19937_64 rng(11);
  int found = 0, swapped = 0, false_positives = 0;
  const int trials = 2000;
  for (int i = 0; i < trials; ++i) {
    for (const BoxDetection& d : SimulateDetections(scene, objects, rng)) {
      if (d.label != "door" && d.label != "file cabinet") {
        ++false_positives;
        EXPECT_LE(d.score, 0.45);
        continue;
      }
      // Door-sized box near the mask (jitter sigma 4 % of the size).
      if (std::abs(d.x_min - 40) > 12 || std::abs(d.y_max - 99) > 16) {
        ++false_positives;  // a false positive that happens to carry a door label
        continue;
      }
      ++found;
      swapped += d.label == "file cabinet";
    }
  }
  // Miss rate 0.08 + 0.5 exp(-0.25 / 0.01) ~ 8 %, swap rate 12 %, false
  // positives in 25 % of the frames.
  EXPECT_NEAR(static_cast<double>(found) / trials, 0.92, 0.03);
  EXPECT_NEAR(static_cast<double>(swapped) / found, 0.12, 0.03);
  EXPECT_NEAR(static_cast<double>(false_positives) / trials, 0.25, 0.04);
  // Nothing visible: only false positives.
  const cv::Mat empty(120, 160, CV_32SC1, cv::Scalar(-1));
  for (const BoxDetection& d : SimulateDetections(scene, empty, rng)) EXPECT_LE(d.score, 0.45);
}

class SynthSequenceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("semap_test_synth_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    SynthConfig config;
    config.width = 160;
    config.height = 120;
    config.frames = 6;
    config.seed = 7;
    for (const char* name : {"a", "b"}) {
      fs::create_directories(root_ / name);
      report_ = WriteSynthSequence((root_ / name).string(), config);
    }
    config.seed = 8;
    fs::create_directories(root_ / "c");
    WriteSynthSequence((root_ / "c").string(), config);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path root_;
  static SynthReport report_;
};
fs::path SynthSequenceTest::root_;
SynthReport SynthSequenceTest::report_;

TEST_F(SynthSequenceTest, IsReadableAsATumSequence) {
  const Sequence seq = OpenSequence((root_ / "a").string());
  ASSERT_EQ(seq.frames.size(), 6u);
  EXPECT_EQ(seq.intrinsics.width, 160);
  EXPECT_DOUBLE_EQ(seq.intrinsics.fx, 131.25);
  ASSERT_TRUE(seq.groundtruth.has_value());
  EXPECT_EQ(seq.groundtruth->size(), 6u);
  EXPECT_NE(seq.frames[0].depth_timestamp, seq.frames[0].timestamp);
  EXPECT_LT(std::abs(seq.frames[0].depth_timestamp - seq.frames[0].timestamp), 0.01);
  const cv::Mat depth = cv::imread(seq.frames[0].depth_path, cv::IMREAD_UNCHANGED);
  EXPECT_EQ(depth.type(), CV_16UC1);
  EXPECT_GT(cv::countNonZero(depth), 160 * 120 / 2);
  const cv::Mat color = cv::imread(seq.frames[0].color_path, cv::IMREAD_UNCHANGED);
  EXPECT_EQ(color.type(), CV_8UC3);
}

TEST_F(SynthSequenceTest, LabelsAreDistributions) {
  std::ifstream in(root_ / "a" / "labels.csv");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const std::vector<std::string> header = Split(line, ',');
  EXPECT_EQ(header[0], "timestamp");
  EXPECT_GE(header.size(), 101u);
  int rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = Split(line, ',');
    ASSERT_EQ(cells.size(), header.size());
    double sum = 0.0;
    for (size_t i = 1; i < cells.size(); ++i) {
      const double p = std::stod(cells[i]);
      ASSERT_TRUE(std::isfinite(p));
      ASSERT_GE(p, 0.0);
      sum += p;
    }
    EXPECT_NEAR(sum, 1.0, 1e-4);
    ++rows;
  }
  EXPECT_EQ(rows, 6);
}

TEST_F(SynthSequenceTest, DetectionsLieInTheImage) {
  const std::vector<std::string> classes = report_.classes;
  std::ifstream in(root_ / "a" / "detections.csv");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "timestamp,label,score,x_min,y_min,x_max,y_max");
  int rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> c = Split(line, ',');
    ASSERT_EQ(c.size(), 7u);
    EXPECT_NE(std::find(classes.begin() + 1, classes.end(), c[1]), classes.end()) << c[1];
    const double score = std::stod(c[2]);
    EXPECT_GT(score, 0.0);
    EXPECT_LE(score, 1.0);
    const double x0 = std::stod(c[3]), y0 = std::stod(c[4]), x1 = std::stod(c[5]), y1 = std::stod(c[6]);
    EXPECT_GE(x0, 0.0);
    EXPECT_GE(y0, 0.0);
    EXPECT_LE(x1, 159.0);
    EXPECT_LE(y1, 119.0);
    EXPECT_LT(x0, x1);
    EXPECT_LT(y0, y1);
    ++rows;
  }
  EXPECT_GT(rows, 0);
  // The detections reader accepts the file.
  EXPECT_EQ(ReadDetections((root_ / "a" / "detections.csv").string(), SynthIntrinsics(160, 120)).size(),
            static_cast<size_t>(rows));
}

TEST_F(SynthSequenceTest, GroundTruthSurface) {
  std::ifstream in(root_ / "a" / "gt_classes.txt");
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "background");
  pcl::PointCloud<pcl::PointXYZL> gt;
  LoadCloud((root_ / "a" / "gt_labels.pcd").string(), gt);
  EXPECT_EQ(gt.size(), report_.gt_points);
  EXPECT_GT(gt.size(), 1000u);
  bool has_object = false;
  const Eigen::AlignedBox3f room = MakeScene("office").room_W.cast<float>();
  for (const pcl::PointXYZL& p : gt) {
    ASSERT_LT(p.label, report_.classes.size());
    has_object |= p.label > 0;
    EXPECT_TRUE(room.exteriorDistance(p.getVector3fMap()) < 1e-3f);
  }
  EXPECT_TRUE(has_object);
}

TEST_F(SynthSequenceTest, DeterministicForASeed) {
  for (const char* file : {"labels.csv", "detections.csv", "depth.txt", "depth/000003.png", "rgb/000003.png",
                           "gt_labels.pcd", "groundtruth.txt"}) {
    EXPECT_EQ(ReadAll(root_ / "a" / file), ReadAll(root_ / "b" / file)) << file;
  }
  EXPECT_NE(ReadAll(root_ / "a" / "labels.csv"), ReadAll(root_ / "c" / "labels.csv"));
  EXPECT_NE(ReadAll(root_ / "a" / "depth/000003.png"), ReadAll(root_ / "c" / "depth/000003.png"));
}

TEST(SynthConfig, RejectsBadValues) {
  SynthConfig config;
  config.width = 0;
  EXPECT_THROW(Validate(config), UsageError);
  config = SynthConfig{};
  config.frames = -1;
  EXPECT_THROW(Validate(config), UsageError);
  config = SynthConfig{};
  config.scene = "castle";
  EXPECT_THROW(Validate(config), UsageError);
  config = SynthConfig{};
  config.trajectory = "fly";
  EXPECT_THROW(Validate(config), UsageError);
  config = SynthConfig{};
  config.gt_voxel_m = 0.0;
  EXPECT_THROW(Validate(config), UsageError);
  EXPECT_NO_THROW(Validate(SynthConfig{}));
}

int RunSemap(const std::string& args) {
  const std::string command = std::string(SEMAP_BINARY) + " " + args + " >/dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SynthCli, UsageErrorsAndEvaluationOfTheGroundTruthItself) {
  const fs::path dir = fs::temp_directory_path() / ("semap_test_synth_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  EXPECT_EQ(RunSemap("synth " + dir.string() + " --size 10x"), 2);
  EXPECT_EQ(RunSemap("synth " + dir.string() + " --size 0x0"), 2);
  EXPECT_EQ(RunSemap("synth " + dir.string() + " --frames 0"), 2);
  EXPECT_EQ(RunSemap("synth " + dir.string() + " --scene castle"), 2);
  EXPECT_EQ(RunSemap("synth " + dir.string() + " --trajectory fly"), 2);
  EXPECT_EQ(RunSemap("synth --help"), 0);
  EXPECT_FALSE(fs::exists(dir));
  const fs::path seq = dir / "seq";
  ASSERT_EQ(RunSemap("synth " + seq.string() + " --size 160x120 --frames 3 --quiet"), 0);
  EXPECT_TRUE(fs::exists(seq / "summary.json"));
  // Running again into the same directory replaces the previous result.
  ASSERT_EQ(RunSemap("synth " + seq.string() + " --size 160x120 --frames 3 --quiet --trajectory walk"), 0);
  // A "prediction" that is the ground truth itself scores a mean IoU of 1.
  const fs::path pred = dir / "pred";
  fs::create_directories(pred);
  fs::copy_file(seq / "gt_labels.pcd", pred / "map.pcd");
  fs::copy_file(seq / "gt_classes.txt", pred / "classes.txt");
  const fs::path json = dir / "scores.json";
  ASSERT_EQ(RunSemap("eval semantic --pred " + pred.string() + " --gt " + seq.string() + " --json " + json.string()), 0);
  const std::string scores = ReadAll(json);
  EXPECT_NE(scores.find("\"mean_iou\": 1.0"), std::string::npos) << scores;
  EXPECT_EQ(RunSemap("eval semantic --pred " + (dir / "none").string() + " --gt " + seq.string()), 1);
  std::ofstream(pred / "map.pcd") << "garbage";
  EXPECT_EQ(RunSemap("eval semantic --pred " + pred.string() + " --gt " + seq.string()), 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace semap
