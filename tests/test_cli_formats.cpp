// semap map --formats through the real binary: the label clouds and the
// merged map in PCD, PLY or both, the same points in each; a PLY-only result
// is still read by eval semantic and semap objects; a bad value is named.
#include <gtest/gtest.h>

#include <filesystem>

#include "semap/io/cloud_file.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> FilesIn(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

size_t CountWithSuffix(const std::vector<std::string>& names, const std::string& suffix) {
  return std::count_if(names.begin(), names.end(), [&](const std::string& n) {
    return n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0;
  });
}

TEST(CliFormats, EachFormatHoldsTheSamePointsAndPlyAloneIsStillReadable) {
  const test::TempDir dir("cli_formats");
  const std::string seq = dir / "seq";
  std::string err;
  ASSERT_EQ(test::RunSemap("synth " + seq + " --frames 9 --size 320x240 -q", nullptr, &err), 0) << err;
  const std::string map = "map " + seq + " --method posts --poses groundtruth --no-plots -q";
  ASSERT_EQ(test::RunSemap(map + " --out " + (dir / "both"), nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap(map + " --formats pcd --out " + (dir / "pcd"), nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap(map + " --formats ply --out " + (dir / "ply"), nullptr, &err), 0) << err;

  const auto both = FilesIn(dir / "both/labels"), pcd = FilesIn(dir / "pcd/labels"), ply = FilesIn(dir / "ply/labels");
  const size_t labels = CountWithSuffix(both, ".pcd");
  ASSERT_GT(labels, 0u);
  EXPECT_EQ(CountWithSuffix(both, ".ply"), labels);
  EXPECT_EQ(CountWithSuffix(pcd, ".pcd"), labels);
  EXPECT_EQ(CountWithSuffix(pcd, ".ply"), 0u);
  EXPECT_EQ(CountWithSuffix(ply, ".ply"), labels);
  EXPECT_EQ(CountWithSuffix(ply, ".pcd"), 0u);
  EXPECT_TRUE(fs::exists(dir / "pcd/map.pcd"));
  EXPECT_FALSE(fs::exists(dir / "pcd/map.ply"));
  EXPECT_TRUE(fs::exists(dir / "ply/map.ply"));
  EXPECT_FALSE(fs::exists(dir / "ply/map.pcd"));
  EXPECT_TRUE(fs::exists(dir / "ply/cloud.pcd"));  // the registered map stays PCD
  // The same files byte for byte where both are written.
  EXPECT_EQ(test::ReadText(dir / "pcd/map.pcd"), test::ReadText(dir / "both/map.pcd"));
  EXPECT_EQ(test::ReadText(dir / "ply/map.ply"), test::ReadText(dir / "both/map.ply"));
  pcl::PointCloud<pcl::PointXYZRGBL> from_pcd, from_ply;
  LoadCloud(dir / "both/map.pcd", from_pcd);
  LoadCloud(dir / "both/map.ply", from_ply);
  ASSERT_EQ(from_pcd.size(), from_ply.size());
  ASSERT_GT(from_pcd.size(), 0u);
  for (size_t i = 0; i < from_pcd.size(); i += 97) {
    EXPECT_EQ(from_pcd[i].getVector3fMap(), from_ply[i].getVector3fMap());
    EXPECT_EQ(from_pcd[i].label, from_ply[i].label);
  }
  // index.csv names the files that exist.
  EXPECT_NE(test::ReadText(dir / "ply/labels/index.csv").find(".ply"), std::string::npos);
  EXPECT_EQ(test::ReadText(dir / "ply/labels/index.csv").find(".pcd"), std::string::npos);

  // eval semantic and semap objects read the PLY-only result as the other.
  std::string from_both, from_ply_only;
  ASSERT_EQ(test::RunSemap("eval semantic --pred " + (dir / "both") + " --gt " + seq, &from_both, &err), 0) << err;
  ASSERT_EQ(test::RunSemap("eval semantic --pred " + (dir / "ply") + " --gt " + seq, &from_ply_only, &err), 0) << err;
  EXPECT_EQ(from_ply_only, from_both);
  ASSERT_EQ(test::RunSemap("objects " + (dir / "ply") + " --no-plots --out " + (dir / "objects"), nullptr, &err), 0)
      << err;
  EXPECT_TRUE(fs::exists(dir / "objects/objects.json"));

  // A bad value: exit 2, the flag named, nothing written.
  EXPECT_EQ(test::RunSemap(map + " --formats obj --out " + (dir / "bad"), nullptr, &err), 2);
  EXPECT_NE(err.find("--formats"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  EXPECT_EQ(test::RunSemap(map + " --formats pcd,pcd --out " + (dir / "bad"), nullptr, &err), 2);
}

}  // namespace
}  // namespace semap
