// `semap map` end to end on a real recording: the 7-Scenes redkitchen of
// ../shared/data with its real SqueezeNet labels.csv (1000 ImageNet columns,
// hysteresis) and its real Yolo-Fastest detections.csv (posts). The selected
// labels are checked against the paper's preselection (Table I) recomputed
// here from labels.csv. Skipped when ../shared is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "semap/io/cloud_file.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

std::string Redkitchen() {
  const std::string dir = std::string(SEMAP_SHARED_DIR) + "/data/redkitchen";
  return fs::exists(dir + "/labels.csv") && fs::exists(dir + "/detections.csv") ? dir : "";
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  return fields;
}

/// Sec. III-B by hand: the `n` columns of labels.csv with the largest sum of
/// probabilities over the rows, largest first.
std::vector<std::string> TopLabels(const std::string& path, size_t n) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> names = SplitCsvLine(line);
  std::vector<double> sums(names.size(), 0.0);
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = SplitCsvLine(line);
    for (size_t c = 1; c < fields.size() && c < names.size(); ++c) sums[c] += std::stod(fields[c]);
  }
  std::vector<size_t> order;
  for (size_t c = 1; c < names.size(); ++c) order.push_back(c);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return sums[a] > sums[b]; });
  std::vector<std::string> top;
  for (size_t i = 0; i < n && i < order.size(); ++i) top.push_back(names[order[i]]);
  return top;
}

TEST(RealSequence, RedkitchenHysteresisSelectsThePapersTopLabelsAndMapsThem) {
  const std::string seq = Redkitchen();
  if (seq.empty()) GTEST_SKIP() << "../shared/data/redkitchen not available";
  test::TempDir dir("real_hysteresis");
  const std::string out = dir / "out";
  std::string err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --poses groundtruth --stride 2 -q --out " + out, nullptr, &err), 0) << err;

  const auto summary = nlohmann::json::parse(test::ReadText(out + "/summary.json"));
  EXPECT_EQ(summary["frames"]["integrated"], 200);
  // Most of the 15 labels never reach Th1 after renormalization: some hold points.
  std::vector<std::string> selected;
  int with_points = 0;
  for (const auto& label : summary["labels"]) {
    selected.push_back(label["label"]);
    with_points += label["points"].get<int>() > 0;
  }
  EXPECT_GT(with_points, 0);
  // The default top-15 preselection, in ranking order.
  EXPECT_EQ(selected, TopLabels(seq + "/labels.csv", 15));
  pcl::PointCloud<pcl::PointXYZRGBL> map;
  LoadCloud(out + "/map.pcd", map);
  EXPECT_GT(map.size(), 10000u);
}

TEST(RealSequence, RedkitchenPostsLabelsTheMapFromTheRealDetections) {
  const std::string seq = Redkitchen();
  if (seq.empty()) GTEST_SKIP() << "../shared/data/redkitchen not available";
  test::TempDir dir("real_posts");
  const std::string out = dir / "out";
  std::string err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --method posts --poses groundtruth --stride 2 -q --out " + out, nullptr,
                           &err),
            0)
      << err;
  const auto summary = nlohmann::json::parse(test::ReadText(out + "/summary.json"));
  // Every label with points is one the detector reported in detections.csv.
  std::ifstream in(seq + "/detections.csv");
  std::string line;
  std::getline(in, line);
  std::map<std::string, int> detected;
  while (std::getline(in, line)) ++detected[SplitCsvLine(line)[1]];
  ASSERT_GT(summary["labels"].size(), 0u);
  int labeled = 0;
  for (const auto& label : summary["labels"]) {
    EXPECT_TRUE(detected.count(label["label"])) << label["label"];
    labeled += label["points"].get<int>();
  }
  EXPECT_GT(summary["posts"]["posts_stored"].get<int>(), 0);
  EXPECT_GT(labeled, 1000);
  // The posts label points_labeled voxels; the objects step's refinement
  // (on by default) turns them into the labels written.
  ASSERT_TRUE(summary["objects"]["refined"].get<bool>());
  EXPECT_EQ(summary["posts"]["points_labeled"].get<int>(),
            summary["objects"]["refinement"]["labeled_voxels_before"].get<int>());
  EXPECT_EQ(labeled, summary["objects"]["refinement"]["labeled_voxels_after"].get<int>());
  pcl::PointCloud<pcl::PointXYZRGBL> map;
  LoadCloud(out + "/map.pcd", map);
  EXPECT_EQ(static_cast<int>(map.size()), labeled);
}

}  // namespace
}  // namespace semap
