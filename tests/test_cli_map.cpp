// End-to-end tests of `semap map` through the real binary: outputs on a tiny
// generated sequence, --config round trip, and every bad-input case of the
// foundation issue (one clear message naming the file, non-zero exit, no
// output directory).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "semap/io/cloud_file.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

TEST(CliMap, WritesEveryOutputAndTheyParse) {
  test::TempDir dir("cli_map");
  const std::string seq = dir / "seq", out = dir / "out";
  test::WriteTinySequence(seq, 6);
  std::string stdout_text, stderr_text;
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + out + " --poses groundtruth --top-n 2 --voxel 0.02", &stdout_text, &stderr_text), 0)
      << stderr_text;
  EXPECT_NE(stdout_text.find(out), std::string::npos);
  for (const char* f : {"labels/a.pcd", "labels/a.ply", "labels/b.pcd", "labels/b.ply", "map.pcd", "map.ply",
                        "classes.txt", "poses.txt", "labels_selected.csv", "profile.csv", "summary.json",
                        "config.ini"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
  EXPECT_FALSE(fs::exists(fs::path(out) / "labels/c.pcd"));  // not in the top 2
  const auto summary = nlohmann::json::parse(test::ReadText(out + "/summary.json"));
  EXPECT_EQ(summary["frames"]["integrated"], 6);
  ASSERT_EQ(summary["labels"].size(), 2u);
  // "b" (sum 2.4) ranks above "a" (sum 2.4 - ...) ; both clouds hold points.
  pcl::PointCloud<pcl::PointXYZRGBL> map;
  LoadCloud(out + "/map.pcd", map);
  EXPECT_GT(map.size(), 0u);
  const std::string classes = test::ReadText(out + "/classes.txt");
  EXPECT_EQ(std::count(classes.begin(), classes.end(), '\n'), 2);
  const std::string profile = test::ReadText(out + "/profile.csv");
  EXPECT_EQ(std::count(profile.begin(), profile.end(), '\n'), 7);  // header + 6 frames
  EXPECT_EQ(test::ReadText(out + "/labels_selected.csv").rfind("label,summed_probability,selected\n", 0), 0u);

  // --config reads the written configuration back; flags override it.
  const std::string again = dir / "again";
  ASSERT_EQ(test::RunSemap("map --config " + out + "/config.ini --out " + again + " -q"), 0);
  const auto summary2 = nlohmann::json::parse(test::ReadText(again + "/summary.json"));
  EXPECT_EQ(summary2["labels"], summary["labels"]);
  EXPECT_EQ(summary2["config"]["voxel"], 0.02);
  ASSERT_EQ(test::RunSemap("map --config " + out + "/config.ini --out " + again + " -q --voxel 0.05"), 0);
  EXPECT_EQ(nlohmann::json::parse(test::ReadText(again + "/summary.json"))["config"]["voxel"], 0.05);
}

struct BadInput {
  const char* name;
  std::function<void(const std::string& seq)> damage;
  const char* file;   ///< file the message must name (relative to the sequence)
  const char* words;  ///< part of the message
  int exit_code;
};

TEST(CliMap, BadInputGetsOneClearMessageAndNoOutput) {
  const std::vector<BadInput> cases = {
      {"missing directory", [](const std::string& s) { fs::remove_all(s); }, "", "does not exist", 1},
      {"missing rgb list", [](const std::string& s) { fs::remove(s + "/rgb.txt"); }, "rgb.txt", "missing", 1},
      {"missing depth list", [](const std::string& s) { fs::remove(s + "/depth.txt"); }, "depth.txt", "missing", 1},
      {"malformed list line", [](const std::string& s) { test::WriteText(s + "/rgb.txt", "100.0 rgb/000000.png\nxyz\n"); },
       "rgb.txt:2", "expected 'timestamp path'", 1},
      {"missing labels", [](const std::string& s) { fs::remove(s + "/labels.csv"); }, "labels.csv", "missing", 1},
      {"corrupt image", [](const std::string& s) { test::WriteText(s + "/rgb/000003.png", "garbage"); },
       "rgb/000003.png", "cannot decode", 1},
      {"unreadable image", [](const std::string& s) { fs::remove(s + "/depth/000002.png"); }, "depth/000002.png",
       "missing", 1},
      {"8-bit depth",
       [](const std::string& s) { cv::imwrite(s + "/depth/000001.png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(9))); },
       "depth/000001.png", "8-bit", 1},
      {"wrong-size depth",
       [](const std::string& s) { cv::imwrite(s + "/depth/000001.png", cv::Mat(48, 64, CV_16UC1, cv::Scalar(9))); },
       "depth/000001.png", "64x48", 1},
      {"malformed labels row",
       [](const std::string& s) {
         auto t = test::ReadText(s + "/labels.csv");
         test::WriteText(s + "/labels.csv", t + "200.0,0.5\n");
       },
       "labels.csv:8", "expected 4 fields", 1},
      {"NaN probability",
       [](const std::string& s) {
         auto t = test::ReadText(s + "/labels.csv");
         test::WriteText(s + "/labels.csv", t.substr(0, t.find('\n') + 1) + "100.0,nan,0.5,0.5\n" +
                                                t.substr(t.find('\n', t.find('\n') + 1) + 1));
       },
       "labels.csv:2", "NaN", 1},
      {"negative probability",
       [](const std::string& s) {
         auto t = test::ReadText(s + "/labels.csv");
         test::WriteText(s + "/labels.csv", t.substr(0, t.find('\n') + 1) + "100.0,-0.2,0.5,0.5\n" +
                                                t.substr(t.find('\n', t.find('\n') + 1) + 1));
       },
       "labels.csv:2", "negative", 1},
      {"unknown labels timestamp",
       [](const std::string& s) {
         auto t = test::ReadText(s + "/labels.csv");
         test::WriteText(s + "/labels.csv", t + "500.0,0.2,0.4,0.4\n");
       },
       "labels.csv:8", "matches no color frame", 1},
      {"frame without labels",
       [](const std::string& s) {
         auto t = test::ReadText(s + "/labels.csv");
         test::WriteText(s + "/labels.csv", t.substr(0, t.rfind('\n', t.size() - 2) + 1));
       },
       "labels.csv", "no row for the frame", 1},
      {"invalid intrinsics", [](const std::string& s) { test::WriteText(s + "/camera.yaml", "fx: -525\n"); },
       "camera.yaml", "fx", 1},
      {"empty sequence", [](const std::string& s) { test::WriteText(s + "/rgb.txt", "# no frames\n"); }, "rgb.txt",
       "empty", 1},
      {"unmatched depth", [](const std::string& s) { test::WriteText(s + "/depth.txt", "900.0 depth/000000.png\n"); },
       "", "empty sequence", 1},
      {"no pose for any frame",
       [](const std::string& s) { test::WriteText(s + "/groundtruth.txt", "5000 0 0 0 0 0 0 1\n"); },
       "groundtruth.txt", "no frame time", 1},
  };
  test::TempDir dir("cli_bad");
  int i = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string seq = dir / ("seq" + std::to_string(i)), out = dir / ("out" + std::to_string(i));
    ++i;
    test::WriteTinySequence(seq, 6);
    c.damage(seq);
    std::string err;
    EXPECT_EQ(test::RunSemap("map " + seq + " --out " + out + " --poses groundtruth -q", nullptr, &err), c.exit_code);
    EXPECT_NE(err.find(seq + (c.file[0] ? std::string("/") + c.file : "")), std::string::npos) << err;
    EXPECT_NE(err.find(c.words), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_EQ(err.rfind("semap: ", 0), 0u) << err;
    EXPECT_FALSE(fs::exists(out)) << "an output directory was left for a failed run";
    for (const auto& e : fs::directory_iterator(dir.path())) {
      EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
    }
  }
}

TEST(CliMap, PostsFarFromTheOriginAreOneClearError) {
  // Stored posts live within +-512 m of the world origin: the bundled sample
  // with its poses moved 1 km away fails with one message and no output.
  test::TempDir dir("cli_far_posts");
  const std::string sample = std::string(SEMAP_SOURCE_DIR) + "/data/sample";
  std::ifstream in(sample + "/groundtruth.txt");
  std::ofstream poses(dir / "far.txt");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    double t, x;
    std::string rest;
    row >> t >> x;
    std::getline(row, rest);
    poses << std::setprecision(17) << t << " " << x + 1000.0 << rest << "\n";
  }
  poses.close();
  std::string err;
  EXPECT_EQ(test::RunSemap("map " + sample + " --method posts --poses " + (dir / "far.txt") + " --out " + (dir / "o") + " -q",
                           nullptr, &err),
            1);
  EXPECT_NE(err.find("outside +-512 m of the world origin"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST(CliMap, UsageErrorsExitTwo) {
  test::TempDir dir("cli_usage");
  const std::string seq = dir / "seq";
  test::WriteTinySequence(seq, 3);
  std::string err;
  EXPECT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "o") + " --th1 0.3 --th2 0.5", nullptr, &err), 2);
  EXPECT_NE(err.find("--th2"), std::string::npos) << err;
  EXPECT_EQ(test::RunSemap("map " + seq, nullptr, &err), 2);  // no --out
  EXPECT_NE(err.find("out"), std::string::npos) << err;
  EXPECT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "o") + " --bogus", nullptr, &err), 2);
  EXPECT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "o") + " --crop sphere", nullptr, &err), 2);
  EXPECT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "o") + " --keep zebra", nullptr, &err), 2);
  EXPECT_EQ(test::RunSemap("frobnicate", nullptr, &err), 2);
  EXPECT_FALSE(fs::exists(dir / "o"));
  std::string out;
  EXPECT_EQ(test::RunSemap("map --help", &out), 0);
  EXPECT_NE(out.find("Examples"), std::string::npos);
  EXPECT_EQ(test::RunSemap("--version", &out), 0);
  EXPECT_EQ(out.rfind("semap ", 0), 0u);
}

}  // namespace
}  // namespace semap
