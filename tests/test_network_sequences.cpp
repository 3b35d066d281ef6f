// semap classify / detect on the real recordings of ../shared/data reproduce
// the labels.csv (SqueezeNet v1.0) and detections.csv (Yolo-Fastest-1.1-XL)
// stored beside them, and semap map reads what they wrote. To stay within a
// few seconds: princeton-box whole (50 frames) and the first 60 frames of
// redkitchen, listed by absolute path in a temporary sequence. Skipped when
// ../shared is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "semap/io/detections.hpp"
#include "semap/io/labels.hpp"
#include "semap/io/sequence.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

/// The first `frames` entries of `list` (rgb.txt, depth.txt) with absolute paths.
std::string FirstEntries(const std::string& seq, const std::string& list, int frames) {
  std::ifstream in(seq + "/" + list);
  std::ostringstream out;
  std::string line;
  for (int n = 0; n < frames && std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string timestamp, path;
    fields >> timestamp >> path;
    out << timestamp << " " << seq << "/" << path << "\n";
    ++n;
  }
  return out.str();
}

/// A sequence in `dir` made of the first `frames` frames of `seq` (its images read in place).
void WriteFirstFrames(const std::string& seq, int frames, const std::string& dir) {
  test::WriteText(dir + "/rgb.txt", FirstEntries(seq, "rgb.txt", frames));
  test::WriteText(dir + "/depth.txt", FirstEntries(seq, "depth.txt", frames));
  for (const char* file : {"camera.yaml", "groundtruth.txt"})
    test::WriteText(dir + "/" + file, test::ReadText(seq + "/" + file));
}

std::string Quiet(const std::string& args) { return args + " -q"; }

/// Compares our labels.csv with the recorded one over our rows: the same
/// header, probabilities within 0.02, the same top-1 label in >= 98 % of rows.
void ExpectSameLabels(const std::string& ours_path, const std::string& recorded_path) {
  const LabelTable ours = ReadLabelsCsv(ours_path), recorded = ReadLabelsCsv(recorded_path);
  ASSERT_EQ(ours.names, recorded.names);
  std::map<long long, Eigen::Index> recorded_row;  // by time in microseconds
  for (size_t r = 0; r < recorded.timestamps.size(); ++r) recorded_row[std::llround(recorded.timestamps[r] * 1e6)] = r;
  int same_top1 = 0;
  float max_difference = 0;
  for (size_t r = 0; r < ours.timestamps.size(); ++r) {
    const auto it = recorded_row.find(std::llround(ours.timestamps[r] * 1e6));
    ASSERT_NE(it, recorded_row.end()) << "no recorded row at " << ours.timestamps[r];
    const Eigen::RowVectorXf a = ours.probabilities.row(r), b = recorded.probabilities.row(it->second);
    max_difference = std::max(max_difference, (a - b).cwiseAbs().maxCoeff());
    Eigen::Index top_a = 0, top_b = 0;
    a.maxCoeff(&top_a);
    b.maxCoeff(&top_b);
    same_top1 += top_a == top_b;
  }
  EXPECT_LE(max_difference, 0.02f);
  EXPECT_GE(same_top1, 0.98 * ours.timestamps.size()) << same_top1 << " of " << ours.timestamps.size();
}

/// Label-count recall of our boxes against the recorded ones up to our last
/// frame: sum over labels of min(ours, recorded) / recorded boxes >= 0.9.
void ExpectSameDetections(const std::string& seq, const std::string& ours_path, const std::string& recorded_path) {
  const Sequence sequence = OpenSequence(seq);
  const std::vector<DetectionRow> ours = ReadDetections(ours_path, sequence.intrinsics);
  const std::vector<DetectionRow> recorded = ReadDetections(recorded_path, sequence.intrinsics);
  const double last_time = sequence.frames.back().timestamp + 1e-3;
  std::map<std::string, int> ours_count, recorded_count;
  for (const DetectionRow& row : ours) ++ours_count[row.detection.label];
  for (const DetectionRow& row : recorded) recorded_count[row.detection.label] += row.timestamp <= last_time;
  int matched = 0, total = 0;
  for (const auto& [label, count] : recorded_count) {
    matched += std::min(count, ours_count[label]);
    total += count;
  }
  ASSERT_GT(total, 0);
  EXPECT_GE(matched, 0.9 * total) << matched << " of " << total << " recorded boxes";
  EXPECT_LE(ours.size(), 1.1 * total);
}

class NetworkRealSequence : public testing::Test {
 protected:
  void SetUp() override {
    shared_ = test::SharedDir();
    models_ = test::SharedModelsDir();
    if (shared_.empty() || models_.empty()) GTEST_SKIP() << "../shared/data or ../shared/models not available";
  }

  std::string Classify(const std::string& seq, const std::string& out) const {
    const std::string net = models_ + "/squeezenet1.0/";
    return Quiet("classify " + seq + " --preset squeezenet1.0 --model " + net +
                 "squeezenet1.0_dc_decoded_fp16.caffemodel --config " + net + "SqueezeNet_deploy.prototxt --out " +
                 out);
  }
  std::string Detect(const std::string& seq, const std::string& out) const {
    const std::string net = models_ + "/yolo-fastest-1.1/";
    return Quiet("detect " + seq + " --preset yolo-fastest-1.1-xl --model " + net +
                 "yolo-fastest-1.1-xl.weights --config " + net + "yolo-fastest-1.1-xl.cfg --classes " + net +
                 "coco.names --out " + out);
  }

  /// Classifies and detects `seq` into `dir`, checks both tables against the
  /// recording `recorded`, then maps `seq` from each with semap map.
  void ReproduceAndMap(const std::string& seq, const std::string& recorded, const test::TempDir& dir, int frames) {
    const std::string labels = dir / "labels.csv", detections = dir / "detections.csv";
    std::string err;
    ASSERT_EQ(test::RunSemap(Classify(seq, labels), nullptr, &err), 0) << err;
    ASSERT_EQ(test::RunSemap(Detect(seq, detections), nullptr, &err), 0) << err;
    ExpectSameLabels(labels, recorded + "/labels.csv");
    EXPECT_EQ(ReadLabelsCsv(labels).timestamps.size(), static_cast<size_t>(frames));
    ExpectSameDetections(seq, detections, recorded + "/detections.csv");

    const std::string map_args = "map " + seq + " --poses groundtruth --stride 2 --out ";
    ASSERT_EQ(test::RunSemap(Quiet(map_args + (dir / "hysteresis") + " --labels " + labels), nullptr, &err), 0) << err;
    ASSERT_EQ(
        test::RunSemap(Quiet(map_args + (dir / "posts") + " --method posts --detections " + detections), nullptr, &err),
        0)
        << err;
    for (const char* method : {"hysteresis", "posts"}) {
      const auto summary = nlohmann::json::parse(test::ReadText(dir / (std::string(method) + "/summary.json")));
      EXPECT_EQ(summary["frames"]["integrated"], frames) << method;
      EXPECT_FALSE(summary["labels"].empty()) << method;
    }
  }

  std::string shared_, models_;
};

TEST_F(NetworkRealSequence, PrincetonBoxTablesAreReproducedAndMapped) {
  const std::string seq = shared_ + "/data/princeton-box";
  test::TempDir dir("network_real_princeton");
  ReproduceAndMap(seq, seq, dir, 50);
}

TEST_F(NetworkRealSequence, RedkitchenFirst60FramesTablesAreReproducedAndMapped) {
  const std::string recorded = shared_ + "/data/redkitchen";
  test::TempDir dir("network_real_redkitchen");
  const std::string seq = dir / "seq";
  WriteFirstFrames(recorded, 60, seq);
  ReproduceAndMap(seq, recorded, dir, 60);
}

}  // namespace
}  // namespace semap
