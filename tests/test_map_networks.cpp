// semap map with the network inside the run (--classifier, --detector): the
// inline output equals what semap classify / detect write, and the map made
// inline equals the map made from those files. Without ../shared only the
// pipeline's inline-detector stage (a scripted detector) and the flag rules run.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>
#include <nlohmann/json.hpp>

#include "semap/base/error.hpp"
#include "semap/mapping/pipeline.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

/// A tiny sequence with ground truth and one box per frame in detections.csv.
void WriteBoxSequence(const std::string& seq, int frames) {
  test::WriteTinySequence(seq, frames);
  std::string rows = "timestamp,label,score,x_min,y_min,x_max,y_max\n";
  for (int i = 0; i < frames; ++i) rows += std::to_string(100.0 + i / 30.0) + ",door,0.9,4,4,28,20,wall,0.3\n";
  test::WriteText(seq + "/detections.csv", rows);
}

PoseConfig GroundTruthPoses() {
  PoseConfig poses;
  poses.source = "groundtruth";
  return poses;
}

/// The boxes of the sequence's detections.csv as the run's input.
MapInputs DetectionsFile(const std::string& seq) {
  MapInputs inputs;
  inputs.detections_path = seq + "/detections.csv";
  return inputs;
}

TEST(MapNetworks, WorkAlongsideTheFinishSeesTheFinishedMapAndItsErrorsReachTheCaller) {
  test::TempDir dir("alongside_finish");
  const std::string seq = dir / "seq";
  WriteBoxSequence(seq, 4);
  const Sequence sequence = OpenSequence(seq);
  const PoseConfig poses = GroundTruthPoses();
  const MapInputs inputs = DetectionsFile(seq);
  for (int threads : {1, 2}) {
    MapConfig config;
    config.method = "posts";
    config.threads = threads;
    int calls = 0;
    size_t voxels_seen = 0;
    std::thread::id where;
    const MapRun run = MapSequence(sequence, inputs, poses, config, {}, [&](const VoxelMap& map) {
      ++calls;
      voxels_seen = map.size();
      where = std::this_thread::get_id();
    });
    EXPECT_EQ(calls, 1) << threads;
    EXPECT_GT(voxels_seen, 0u);
    EXPECT_EQ(voxels_seen, run.mapper.map().size()) << threads;
    EXPECT_EQ(where == std::this_thread::get_id(), threads == 1) << "a second thread only with --threads 2";
    EXPECT_THROW(MapSequence(sequence, inputs, poses, config, {},
                             [](const VoxelMap&) { throw InputError("x", "the work alongside failed"); }),
                 InputError);
  }
}

TEST(MapNetworks, AnInlineDetectorGivesTheMapOfItsBoxesAsAFile) {
  test::TempDir dir("inline_detector");
  const std::string seq = dir / "seq";
  WriteBoxSequence(seq, 6);
  const Sequence sequence = OpenSequence(seq);
  MapConfig config;
  config.method = "posts";
  const PoseConfig poses = GroundTruthPoses();
  const MapInputs from_file = DetectionsFile(seq);
  const MapRun file_run = MapSequence(sequence, from_file, poses, config);

  MapInputs inline_inputs;
  int calls = 0;
  inline_inputs.detect = [&](const cv::Mat& color) {
    EXPECT_EQ(color.type(), CV_8UC3);
    EXPECT_EQ(color.cols, 32);
    ++calls;
    BoxDetection box;
    box.label = "door";
    box.score = 0.9f;
    box.x_min = 4, box.y_min = 4, box.x_max = 28, box.y_max = 20;
    box.alternatives = {{"wall", 0.3f}};
    return std::vector<BoxDetection>{box};
  };
  const MapRun inline_run = MapSequence(sequence, inline_inputs, poses, config);
  EXPECT_EQ(calls, 6);
  EXPECT_FALSE(file_run.result.detected_inline);
  ASSERT_TRUE(inline_run.result.detected_inline);
  ASSERT_EQ(inline_run.result.detections.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(inline_run.result.detections[i].timestamp, sequence.frames[i].timestamp, 1e-9);
    EXPECT_EQ(inline_run.result.detections[i].detection.alternatives.size(), 1u);
  }
  const LabelingMethod& a = file_run.mapper.method();
  const LabelingMethod& b = inline_run.mapper.method();
  ASSERT_EQ(a.label_names(), b.label_names());
  ASSERT_FALSE(a.label_names().empty());
  EXPECT_EQ(a.label_names()[0], "door");
  EXPECT_GT(a.label_clouds().PointCount(0), 0u);
  for (size_t l = 0; l < a.label_names().size(); ++l) {
    EXPECT_EQ(a.label_clouds().PointCount(static_cast<int>(l)), b.label_clouds().PointCount(static_cast<int>(l)));
  }
  EXPECT_EQ(file_run.mapper.map().size(), inline_run.mapper.map().size());
}

TEST(MapNetworks, FlagRulesAreUsageErrorsAndLeaveNoOutput) {
  test::TempDir dir("inline_flags");
  const std::string seq = dir / "seq", out = dir / "out";
  WriteBoxSequence(seq, 3);
  test::WriteText(dir / "net.onnx", "not a network");
  const std::string net = dir / "net.onnx";
  struct Case {
    std::string flags, flag;
  } cases[] = {
      {" --classifier " + net + " --detector " + net + " --classifier-classes coco-80 --detector-classes coco-80",
       "--detector"},
      {" --classifier " + net + " --classifier-classes coco-80 --labels " + seq + "/labels.csv", "--labels"},
      {" --detector " + net + " --detector-classes coco-80 --detections " + seq + "/detections.csv", "--detections"},
      {" --classifier " + net + " --classifier-classes coco-80 --method posts", "--classifier"},
      {" --detector " + net + " --detector-classes coco-80 --method hysteresis", "--detector"},
      {" --classifier " + net, "--classifier-classes"},
      {" --detector " + net + " --detector-classes coco-80 --detector-size 0x3", "--detector-size"},
      {" --classifier " + net + " --classifier-classes coco-80 --classifier-mean 1,2", "--classifier-mean"},
  };
  for (const Case& c : cases) {
    std::string err;
    EXPECT_EQ(test::RunSemap("map " + seq + " --out " + out + " -q" + c.flags, nullptr, &err), 2) << c.flags;
    EXPECT_NE(err.find(c.flag), std::string::npos) << c.flags << "\n" << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_FALSE(fs::exists(out)) << c.flags;
  }
  // A model OpenCV cannot read: one message naming it, exit 1, no output.
  std::string err;
  EXPECT_EQ(test::RunSemap("map " + seq + " --out " + out + " -q --detector " + net + " --detector-classes coco-80",
                           nullptr, &err), 1);
  EXPECT_NE(err.find(net), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(out));
}

/// The shared recording and models, or "" (the test skips).
struct Shared {
  std::string seq, squeeze, yolo;
};
Shared SharedInputs() {
  const std::string root = test::SharedDir();
  if (root.empty() || !fs::exists(root + "/models/squeezenet1.0")) return {};
  return {root + "/data/princeton-box", root + "/models/squeezenet1.0", root + "/models/yolo-fastest-1.1"};
}

TEST(MapNetworks, InlineDetectorMatchesDetectThenMapOnARealRecording) {
  const Shared s = SharedInputs();
  if (s.seq.empty()) GTEST_SKIP() << "../shared/data or ../shared/models not available";
  test::TempDir dir("inline_detector_real");
  const std::string net = " --preset yolo-fastest-1.1-xl --model " + s.yolo + "/yolo-fastest-1.1-xl.weights --config " +
                          s.yolo + "/yolo-fastest-1.1-xl.cfg --classes " + s.yolo + "/coco.names";
  std::string err;
  ASSERT_EQ(test::RunSemap("detect " + s.seq + net + " -q --out " + (dir / "detections.csv"), nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap("map " + s.seq + " -q --method posts --detections " + (dir / "detections.csv") +
                               " --out " + (dir / "from-file"), nullptr, &err), 0) << err;
  const std::string inline_net = " --detector-preset yolo-fastest-1.1-xl --detector " + s.yolo +
                                 "/yolo-fastest-1.1-xl.weights --detector-config " + s.yolo +
                                 "/yolo-fastest-1.1-xl.cfg --detector-classes " + s.yolo + "/coco.names";
  ASSERT_EQ(test::RunSemap("map " + s.seq + " -q" + inline_net + " --out " + (dir / "inline"), nullptr, &err), 0) << err;
  EXPECT_EQ(test::ReadText(dir / "inline/detections.csv"), test::ReadText(dir / "detections.csv"));
  EXPECT_TRUE(test::ReadText(dir / "inline/map.pcd") == test::ReadText(dir / "from-file/map.pcd"))
      << "the inline map differs from the map of its own output file";
  const auto summary = nlohmann::json::parse(test::ReadText(dir / "inline/summary.json"));
  EXPECT_EQ(summary["method"], "posts");
  EXPECT_EQ(summary["network"]["kind"], "detector");
  EXPECT_GT(summary["network"]["network_ms"].get<double>(), 0.0);
  EXPECT_GT(summary["network"]["boxes"].get<int>(), 0);
  EXPECT_EQ(summary["poses"]["source"], "icp");
}

TEST(MapNetworks, InlineClassifierMatchesClassifyThenMapOnARealRecording) {
  const Shared s = SharedInputs();
  if (s.seq.empty()) GTEST_SKIP() << "../shared/data or ../shared/models not available";
  test::TempDir dir("inline_classifier_real");
  const std::string model = s.squeeze + "/squeezenet1.0_dc_decoded_fp16.caffemodel";
  const std::string config = s.squeeze + "/SqueezeNet_deploy.prototxt";
  std::string err;
  ASSERT_EQ(test::RunSemap("classify " + s.seq + " --preset squeezenet1.0 --model " + model + " --config " + config +
                               " -q --out " + (dir / "labels.csv"), nullptr, &err), 0) << err;
  test::WriteText(dir / "drop.txt", "# not in a box of objects\ncarton\n");
  ASSERT_EQ(test::RunSemap("map " + s.seq + " -q --labels " + (dir / "labels.csv") + " --drop-file " +
                               (dir / "drop.txt") + " --out " + (dir / "from-file"), nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap("map " + s.seq + " -q --classifier-preset squeezenet1.0 --classifier " + model +
                               " --classifier-config " + config + " --drop-file " + (dir / "drop.txt") + " --out " +
                               (dir / "inline"), nullptr, &err), 0) << err;
  EXPECT_EQ(test::ReadText(dir / "inline/labels.csv"), test::ReadText(dir / "labels.csv"));
  EXPECT_TRUE(test::ReadText(dir / "inline/map.pcd") == test::ReadText(dir / "from-file/map.pcd"))
      << "the inline map differs from the map of its own output file";
  const auto summary = nlohmann::json::parse(test::ReadText(dir / "inline/summary.json"));
  EXPECT_EQ(summary["network"]["kind"], "classifier");
  EXPECT_TRUE(summary["network"]["softmax_applied"].get<bool>());
  // The dropped label is not among the selected ones.
  const std::string selected = test::ReadText(dir / "inline/classes.txt");
  EXPECT_EQ(selected.find("carton"), std::string::npos) << selected;
}

}  // namespace
}  // namespace semap
