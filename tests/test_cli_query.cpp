// semap query through the real binary on a hand-written objects.json: the
// label, place and size filters, the three formats (JSON keeps the file's
// own records), and the errors (a bad --near, --radius without --near, a
// missing objects.json). Also that semap map writes the objects files.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "semap/io/object_records.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

ObjectRecord Record(int id, const std::string& label, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                    size_t points) {
  ObjectRecord r;
  r.id = id;
  r.label = label;
  r.aabb_min_W = lo;
  r.aabb_max_W = hi;
  r.centroid_W = 0.5 * (lo + hi);
  r.points = points;
  return r;
}

/// Two chairs, a long table, a monitor.
std::string WriteDatabase(const test::TempDir& dir) {
  const std::string out = dir / "out";
  fs::create_directories(out);
  WriteObjectsJson(out + "/objects.json",
                   {Record(1, "chair", {0, 0, 0}, {0.5, 0.5, 1}, 900), Record(2, "chair", {3, 0, 0}, {3.5, 0.5, 1}, 400),
                    Record(3, "table", {0, 1, 0}, {4, 2, 0.8}, 5000), Record(4, "monitor", {1, 1.2, 0.8}, {1.5, 1.3, 1.2}, 300)});
  return out;
}

TEST(CliQuery, FiltersByLabelPlaceAndSize) {
  test::TempDir dir("cli_query");
  const std::string out = WriteDatabase(dir);
  std::string text, err;
  ASSERT_EQ(test::RunSemap("query " + out + " --label chair --format json", &text, &err), 0) << err;
  const auto chairs = nlohmann::json::parse(text);
  ASSERT_EQ(chairs["objects"].size(), 2u);
  EXPECT_EQ(chairs["objects"][0]["id"], 1);
  EXPECT_EQ(chairs["objects"][1]["id"], 2);
  // Same fields as objects.json: the records are the file's own.
  const auto file = nlohmann::json::parse(test::ReadText(out + "/objects.json"));
  EXPECT_EQ(chairs["objects"][1], file["objects"][1]);
  // Within 0.5 m of (2, 0.25, 0.5): the table's box is 0.75 m away, the
  // second chair's 1 m: nothing; within 1 m: the table, then the chair.
  ASSERT_EQ(test::RunSemap("query " + out + " --near 2,0.25,0.5 --radius 0.5 --format json", &text), 0);
  EXPECT_EQ(nlohmann::json::parse(text)["objects"].size(), 0u);
  ASSERT_EQ(test::RunSemap("query " + out + " --near 2,0.25,0.5 --radius 1 --format json", &text), 0);
  const auto near = nlohmann::json::parse(text)["objects"];
  ASSERT_EQ(near.size(), 2u);
  EXPECT_EQ(near[0]["label"], "table");
  EXPECT_EQ(near[1]["id"], 2);
  ASSERT_EQ(test::RunSemap("query " + out + " --min-points 500 --format csv", &text), 0);
  EXPECT_EQ(text.substr(0, 9), "id,label,");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3);  // header, chair 1, table
  ASSERT_EQ(test::RunSemap("query " + out + " --label monitor", &text), 0);
  EXPECT_NE(text.find("monitor"), std::string::npos);
  EXPECT_NE(text.find("1 of 4 objects"), std::string::npos);
}

TEST(CliQuery, BadQueriesAndAMissingDatabaseAreNamed) {
  test::TempDir dir("cli_query_bad");
  const std::string out = WriteDatabase(dir);
  std::string err;
  EXPECT_EQ(test::RunSemap("query " + out + " --near 1,2", nullptr, &err), 2);
  EXPECT_NE(err.find("--near"), std::string::npos);
  EXPECT_EQ(test::RunSemap("query " + out + " --radius 2", nullptr, &err), 2);
  EXPECT_NE(err.find("--radius"), std::string::npos);
  EXPECT_EQ(test::RunSemap("query " + out + " --format yaml", nullptr, &err), 2);
  EXPECT_EQ(test::RunSemap("query " + (dir / "nothing"), nullptr, &err), 1);
  EXPECT_NE(err.find("objects.json"), std::string::npos);
}

TEST(CliQuery, SemapMapWritesTheObjectsFilesUnlessNoObjects) {
  test::TempDir dir("cli_map_objects");
  const std::string seq = dir / "seq";
  test::WriteTinySequence(seq, 6);
  std::string err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "a") + " --poses groundtruth --top-n 2 -q", nullptr, &err), 0)
      << err;
  EXPECT_TRUE(fs::exists(dir / "a/objects.json"));
  EXPECT_TRUE(fs::exists(dir / "a/objects.csv"));
  const auto summary = nlohmann::json::parse(test::ReadText(dir / "a/summary.json"));
  EXPECT_TRUE(summary["objects"]["ran"].get<bool>());
  EXPECT_EQ(summary["objects"]["objects"].get<size_t>(), ReadObjectsJson(dir / "a/objects.json").size());
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "b") + " --poses groundtruth --top-n 2 -q --no-objects"), 0);
  EXPECT_FALSE(fs::exists(dir / "b/objects.json"));
  EXPECT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "c") + " --poses groundtruth -q --expect chair=0", nullptr,
                           &err), 2);
  EXPECT_NE(err.find("--expect"), std::string::npos);
}

}  // namespace
}  // namespace semap
