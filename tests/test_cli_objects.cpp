// semap objects through the real binary on semap map results of a synthetic
// room: a --refine none map refined afterwards gives the same objects and
// labels as semap map refining in the run; other settings change the result;
// the result is itself a map semap objects and query read; an older
// cloud.pcd without depth sample counts is read with a note; MAP_DIR is never
// written; bad inputs are named.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "semap/io/cloud_file.hpp"
#include "semap/io/object_records.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

/// A 21-frame synthetic room mapped with posts on ground-truth poses.
class CliObjects : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir("cli_objects");
    const std::string seq = *dir_ / "seq";
    std::string err;
    ASSERT_EQ(test::RunSemap("synth " + seq + " --frames 21 --size 320x240 -q", nullptr, &err), 0) << err;
    const std::string map = "map " + seq + " --method posts --poses groundtruth --no-plots -q --out ";
    ASSERT_EQ(test::RunSemap(map + (*dir_ / "refined"), nullptr, &err), 0) << err;
    ASSERT_EQ(test::RunSemap(map + (*dir_ / "none") + " --refine none", nullptr, &err), 0) << err;
    ASSERT_EQ(test::RunSemap(map + (*dir_ / "merged") + " --noise-merge 2", nullptr, &err), 0) << err;
    ASSERT_EQ(test::RunSemap(map + (*dir_ / "merged-none") + " --noise-merge 2 --refine none", nullptr, &err), 0)
        << err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static test::TempDir* dir_;
};

test::TempDir* CliObjects::dir_ = nullptr;

nlohmann::json Json(const std::string& path) { return nlohmann::json::parse(test::ReadText(path)); }

TEST_F(CliObjects, RefiningASavedMapGivesWhatTheRunGives) {
  const test::TempDir& dir = *dir_;
  const auto before = test::FileContents(dir / "none");
  std::string text, err;
  ASSERT_EQ(test::RunSemap("objects " + (dir / "none") + " --out " + (dir / "after") + " --no-plots", &text, &err), 0)
      << err;
  EXPECT_NE(text.find("refined by segments"), std::string::npos) << text;
  // The input is read only.
  EXPECT_EQ(test::FileContents(dir / "none"), before);
  // The same objects, labels and merged map as semap map refining in its run.
  const auto run = ReadObjectsJson(dir / "refined/objects.json");
  const auto after = ReadObjectsJson(dir / "after/objects.json");
  ASSERT_FALSE(run.empty());
  ASSERT_EQ(after.size(), run.size());
  for (size_t i = 0; i < run.size(); ++i) {
    EXPECT_EQ(after[i].label, run[i].label);
    EXPECT_EQ(after[i].points, run[i].points);
    EXPECT_EQ(after[i].frames, run[i].frames);
    EXPECT_EQ(after[i].posts, run[i].posts);
    EXPECT_EQ(after[i].score, run[i].score);
    EXPECT_LT((after[i].centroid_W - run[i].centroid_W).norm(), 1e-6);
  }
  for (const std::string file :
       {"map.pcd", "labels/index.csv", "objects.csv", "cloud.pcd", "posts.csv", "beam_ends.csv", "poses.txt"}) {
    EXPECT_EQ(test::ReadText(dir / ("after/" + file)), test::ReadText(dir / ("refined/" + file))) << file;
  }
  const auto summary = Json(dir / "after/summary.json");
  EXPECT_EQ(summary["command"], "objects");
  EXPECT_TRUE(summary["objects"]["refined"].get<bool>());
  EXPECT_FALSE(summary["objects"]["input_labels_refined"].get<bool>());
  EXPECT_EQ(summary["objects"]["objects"].get<size_t>(), run.size());
}

TEST_F(CliObjects, AMapWhoseNoisyDepthJoinedItsSurfacesReloadsVoxelForVoxel) {
  // --noise-merge moves points along their rays into voxels seen before; the
  // saved map must hold the same voxels when read back, so refining it gives
  // what the run gives.
  const test::TempDir& dir = *dir_;
  std::string err;
  ASSERT_EQ(test::RunSemap("objects " + (dir / "merged-none") + " --out " + (dir / "merged-after") + " --no-plots -q",
                           nullptr, &err),
            0)
      << err;
  const auto merged = Json(dir / "merged/summary.json");
  EXPECT_LT(merged["map"]["voxels"].get<size_t>(), Json(dir / "refined/summary.json")["map"]["voxels"].get<size_t>());
  EXPECT_EQ(Json(dir / "merged-after/summary.json")["map"]["voxels"], merged["map"]["voxels"]);
  const auto run = ReadObjectsJson(dir / "merged/objects.json");
  const auto after = ReadObjectsJson(dir / "merged-after/objects.json");
  ASSERT_FALSE(run.empty());
  ASSERT_EQ(after.size(), run.size());
  for (size_t i = 0; i < run.size(); ++i) EXPECT_EQ(after[i].points, run[i].points) << i;
  EXPECT_EQ(test::ReadText(dir / "merged-after/map.pcd"), test::ReadText(dir / "merged/map.pcd"));
}

TEST_F(CliObjects, ACloudWithoutDepthSampleCountsTakesEveryVoxelWithANote) {
  // cloud.pcd holds each voxel's depth samples ("count", at least 1); the
  // cloud.pcd of an older semap has none: semap objects says so, its
  // centroids take every voxel, and its own cloud.pcd gives 0 (unknown).
  const test::TempDir& dir = *dir_;
  pcl::PointCloud<pcl::PointXYZRGBL> counted;
  ASSERT_TRUE(LoadCountedCloud(dir / "none/cloud.pcd", counted));
  ASSERT_FALSE(counted.empty());
  for (const auto& p : counted) ASSERT_GE(p.label, 1u);
  fs::copy(dir / "none", dir / "uncounted", fs::copy_options::recursive);
  pcl::PointCloud<pcl::PointXYZRGB> plain;
  for (const auto& p : counted) {
    pcl::PointXYZRGB q;
    q.x = p.x, q.y = p.y, q.z = p.z, q.rgba = p.rgba;
    plain.push_back(q);
  }
  SavePcd(dir / "uncounted/cloud.pcd", plain);
  std::string err;
  ASSERT_EQ(test::RunSemap("objects " + (dir / "uncounted") + " --out " + (dir / "uncounted-after") + " --no-plots",
                           nullptr, &err),
            0)
      << err;
  EXPECT_NE(err.find("has no depth samples per voxel"), std::string::npos) << err;
  ASSERT_TRUE(LoadCountedCloud(dir / "uncounted-after/cloud.pcd", counted));
  for (const auto& p : counted) ASSERT_EQ(p.label, 0u);
  // With the counts, no note.
  ASSERT_EQ(test::RunSemap("objects " + (dir / "none") + " --out " + (dir / "counted-after") + " --no-plots", nullptr,
                           &err),
            0)
      << err;
  EXPECT_EQ(err.find("has no depth samples per voxel"), std::string::npos) << err;
}

TEST_F(CliObjects, OtherSettingsChangeTheObjectsAndTheResultIsAMapAgain) {
  const test::TempDir& dir = *dir_;
  std::string err;
  // --refine none on the unrefined map: the labels stay as they were.
  ASSERT_EQ(test::RunSemap("objects " + (dir / "none") + " --out " + (dir / "same") + " --refine none -q", nullptr, &err),
            0)
      << err;
  EXPECT_EQ(test::ReadText(dir / "same/map.pcd"), test::ReadText(dir / "none/map.pcd"));
  EXPECT_TRUE(fs::exists(dir / "same/topdown.png"));
  // A minimum size above every instance leaves none.
  ASSERT_EQ(test::RunSemap("objects " + (dir / "refined") + " --out " + (dir / "big") + " --min-object-points 100000000 -q",
                           nullptr, &err),
            0)
      << err;
  EXPECT_TRUE(ReadObjectsJson(dir / "big/objects.json").empty());
  // The result is a map: semap objects reads it again, semap query answers on it.
  ASSERT_EQ(test::RunSemap("objects " + (dir / "big") + " --out " + (dir / "again") + " -q --no-plots", nullptr, &err), 0)
      << err;
  EXPECT_EQ(ReadObjectsJson(dir / "again/objects.json").size(), ReadObjectsJson(dir / "refined/objects.json").size());
  // Refined labels refined again stay as they were (on this room).
  EXPECT_EQ(test::ReadText(dir / "again/map.pcd"), test::ReadText(dir / "refined/map.pcd"));
  std::string text;
  ASSERT_EQ(test::RunSemap("query " + (dir / "again") + " --format json", &text, &err), 0) << err;
  EXPECT_EQ(nlohmann::json::parse(text)["objects"].size(), ReadObjectsJson(dir / "again/objects.json").size());
  // Replaced only while it is this command's own result.
  ASSERT_EQ(test::RunSemap("objects " + (dir / "refined") + " --out " + (dir / "again") + " -q --no-plots"), 0);
  EXPECT_EQ(test::RunSemap("objects " + (dir / "refined") + " --out " + (dir / "none") + " -q", nullptr, &err), 2);
  EXPECT_NE(err.find("--out"), std::string::npos) << err;
}

TEST_F(CliObjects, AResultWithoutBeamEndsIsJoinedByItsPostsWithANote) {
  // A result of an older semap has no beam_ends.csv: semap objects says so,
  // joins the pieces by their posts only, and its result has none either.
  const test::TempDir& dir = *dir_;
  fs::copy(dir / "none", dir / "old", fs::copy_options::recursive);
  ASSERT_TRUE(fs::remove(dir / "old/beam_ends.csv"));
  std::string err;
  ASSERT_EQ(test::RunSemap("objects " + (dir / "old") + " --out " + (dir / "old-after") + " --no-plots", nullptr, &err), 0)
      << err;
  EXPECT_NE(err.find("has no beam_ends.csv"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "old-after/beam_ends.csv"));
  EXPECT_FALSE(ReadObjectsJson(dir / "old-after/objects.json").empty());
  EXPECT_EQ(Json(dir / "old-after/summary.json")["objects"]["boxes"]["joined"], 0);
  // With the file, no note.
  ASSERT_EQ(test::RunSemap("objects " + (dir / "none") + " --out " + (dir / "new-after") + " --no-plots", nullptr, &err), 0)
      << err;
  EXPECT_EQ(err.find("beam_ends.csv"), std::string::npos) << err;
}

TEST_F(CliObjects, BadMapsAndOutputsAreNamed) {
  const test::TempDir& dir = *dir_;
  std::string err;
  EXPECT_EQ(test::RunSemap("objects " + (dir / "nothing") + " --out " + (dir / "x"), nullptr, &err), 1);
  EXPECT_NE(err.find("nothing"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "x"));
  // --out inside the map it reads.
  EXPECT_EQ(test::RunSemap("objects " + (dir / "refined") + " --out " + (dir / "refined/sub"), nullptr, &err), 2);
  EXPECT_NE(err.find("--out"), std::string::npos) << err;
  // A label file with a point the map does not hold; a summary without the voxel size.
  fs::copy(dir / "refined", dir / "broken", fs::copy_options::recursive);
  fs::copy(dir / "refined", dir / "nosize", fs::copy_options::recursive);
  test::WriteText(dir / "broken/labels/index.csv", "index,label,file,points\n0,thing,labels/thing.pcd,1\n");
  test::WriteText(dir / "broken/labels/thing.pcd",
                  "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 1\nHEIGHT 1\n"
                  "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n100 100 100 0\n");
  EXPECT_EQ(test::RunSemap("objects " + (dir / "broken") + " --out " + (dir / "y"), nullptr, &err), 1);
  EXPECT_NE(err.find("thing.pcd"), std::string::npos) << err;
  EXPECT_NE(err.find("no voxel of cloud.pcd"), std::string::npos) << err;
  auto summary = Json(dir / "nosize/summary.json");
  summary["map"].erase("voxel_m");
  test::WriteText(dir / "nosize/summary.json", summary.dump());
  EXPECT_EQ(test::RunSemap("objects " + (dir / "nosize") + " --out " + (dir / "z"), nullptr, &err), 1);
  EXPECT_NE(err.find("map.voxel_m"), std::string::npos) << err;
  // A voxel of cloud.pcd that is not a finite point (a damaged file).
  fs::copy(dir / "refined", dir / "nan", fs::copy_options::recursive);
  pcl::PointCloud<pcl::PointXYZRGBL> counted;
  ASSERT_TRUE(LoadCountedCloud(dir / "nan/cloud.pcd", counted));
  ASSERT_GT(counted.size(), 8u);
  counted[7].y = std::numeric_limits<float>::quiet_NaN();
  SaveCountedPcd(dir / "nan/cloud.pcd", counted.size(),
                 [&](size_t first, size_t n, pcl::PointXYZRGBL* p) { std::copy_n(&counted[first], n, p); });
  EXPECT_EQ(test::RunSemap("objects " + (dir / "nan") + " --out " + (dir / "v"), nullptr, &err), 1);
  EXPECT_NE(err.find("nan/cloud.pcd"), std::string::npos) << err;
  EXPECT_NE(err.find("point 7 of"), std::string::npos) << err;
  EXPECT_NE(err.find("not a finite number"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "v"));
  EXPECT_FALSE(fs::exists(dir / "y"));
  EXPECT_FALSE(fs::exists(dir / "z"));
  EXPECT_EQ(test::RunSemap("objects " + (dir / "refined") + " --out " + (dir / "w") + " --expect chair=0", nullptr, &err),
            2);
  EXPECT_NE(err.find("--expect"), std::string::npos) << err;
}

}  // namespace
}  // namespace semap
