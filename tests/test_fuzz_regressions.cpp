// Inputs found by the libFuzzer targets (tests/fuzz/, scripts/fuzz.sh) or in
// reviewing what they cover, minimised: each once crashed, ran out of memory
// or escaped as a non-semap exception, and must now be an InputError naming
// the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "semap/base/error.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/mapping/posts_file.hpp"
#include "semap/io/sequence.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

/// Writes `bytes` to dir/name and expects LoadCloud into the point type with
/// every field (x y z rgb label) to throw an InputError naming that file.
void ExpectCloudInputError(const test::TempDir& dir, const std::string& name, const std::string& bytes) {
  const std::string path = dir / name;
  test::WriteText(path, bytes);
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  try {
    LoadCloud(path, cloud);
    ADD_FAILURE() << name << " loaded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), path) << e.what();
  }
}

const char kPcdXyz[] = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n";

// UBSan: -1 is outside the range of uint32 (export.cpp, the label cast);
// fuzz_pcd, minimised.
TEST(FuzzRegressions, PcdNegativeLabel) {
  test::TempDir dir("fuzz_pcd_label");
  ExpectCloudInputError(dir, "label.pcd",
                        "FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nPOINTS 1\nDATA ascii\n0 0 0 -1\n");
  ExpectCloudInputError(dir, "nan.pcd",
                        "FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F F\nPOINTS 1\nDATA binary\n" +
                            std::string(12, '\0') + std::string("\0\0\xc0\x7f", 4));  // a float NaN label
}

// UBSan: 300 is outside the range of uint8 (the red cast); fuzz_ply.
TEST(FuzzRegressions, PlyColourAbove255) {
  test::TempDir dir("fuzz_ply_colour");
  ExpectCloudInputError(dir, "red.ply",
                        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                        "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
                        "end_header\n0 0 0 300 0 0\n");
}

// ASan: heap-buffer-overflow reading the 4 bytes of a 1-byte rgb field at the
// end of a binary record.
TEST(FuzzRegressions, PcdOneByteRgb) {
  test::TempDir dir("fuzz_pcd_rgb");
  ExpectCloudInputError(dir, "rgb.pcd",
                        "FIELDS x y z n rgb\nSIZE 4 4 4 8 1\nTYPE F F F F U\nPOINTS 1\nDATA binary\n" +
                            std::string(21, '\1'));
}

// Out of memory: POINTS, element vertex or COUNT far beyond the file's data
// were reserved or allocated before reading (a 32 GB reserve, a 4 GB record).
TEST(FuzzRegressions, CloudCountsBeyondTheFile) {
  test::TempDir dir("fuzz_cloud_counts");
  ExpectCloudInputError(dir, "points.pcd", std::string(kPcdXyz) + "POINTS 1000000000\nDATA binary\n");
  ExpectCloudInputError(dir, "count.pcd",
                        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1000000000\nPOINTS 1\nDATA binary\n");
  ExpectCloudInputError(dir, "ascii.pcd",
                        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 100000000\nPOINTS 1\nDATA ascii\n1 2 3\n");
  ExpectCloudInputError(dir, "vertex.ply",
                        "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                        "property float y\nproperty float z\nend_header\n");
}

// The check above must not reject a file that holds exactly its points.
TEST(FuzzRegressions, CloudCountsThatFitStillLoad) {
  test::TempDir dir("fuzz_cloud_fit");
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  test::WriteText(dir / "a.pcd", "FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nPOINTS 2\nDATA ascii\n1 2 3 4\n5 6 7 8");
  LoadCloud(dir / "a.pcd", cloud);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud[1].label, 8u);
  EXPECT_FLOAT_EQ(cloud[1].z, 7.0f);
  test::WriteText(dir / "b.pcd", std::string(kPcdXyz) + "POINTS 1\nDATA binary\n" + std::string(12, '\0'));
  LoadCloud(dir / "b.pcd", cloud);
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_FLOAT_EQ(cloud[0].x, 0.0f);
}

// std::out_of_range ("semap: stoi") escaped for a 7-Scenes frame number
// beyond int; found reviewing the 7-Scenes layout the fuzz_seven_scenes
// target opens.
TEST(FuzzRegressions, SevenScenesFrameNumberBeyondInt) {
  test::TempDir dir("fuzz_7scenes_index");
  test::WriteText(dir / "frame-99999999999.color.png", "");
  test::WriteText(dir / "frame-99999999999.depth.png", "");
  try {
    OpenSequence(dir.path().string());
    ADD_FAILURE() << "opened";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), dir / "frame-99999999999.color.png") << e.what();
  }
}

// UBSan: 5.32974e+09 is outside the range of int (posts.cpp, the count
// cast); fuzz_posts_csv, minimised.
TEST(FuzzRegressions, PostsCsvCountBeyondInt) {
  test::TempDir dir("fuzz_posts_count");
  const std::string path = dir / "posts.csv";
  test::WriteText(path, "x,y,z,label,score_max,score_mean,count,strength,timestamp\n"
                        "0.28,3.6,0.71,sofa,1,0.84,5329740000,1,1001.6\n");
  try {
    ReadPostsCsv(path);
    ADD_FAILURE() << "read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), path) << e.what();
    EXPECT_EQ(e.line(), 2) << e.what();
  }
}

// Hang: Boost.ProgramOptions substitutes "%value%" in its message with the
// value, which held "%value%" again, for ever (fuzz_config, a 10 s timeout).
// The error must come back at once as a usage error naming the file.
TEST(FuzzRegressions, ConfigValueWithPlaceholderIsAUsageError) {
  test::TempDir dir("fuzz_config_placeholder");
  const std::string config = dir / "config.ini";
  test::WriteText(config, "stride = 0\npyramid-levels = %value%') for optie\n");
  std::string err;
  EXPECT_EQ(test::RunSemap("map " + (dir / "none") + " --out " + (dir / "out") + " --config " + config + " -q",
                           nullptr, &err),
            2);
  EXPECT_NE(err.find("config.ini:2"), std::string::npos) << err;
}

}  // namespace
}  // namespace semap
