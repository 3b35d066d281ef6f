// Single output files (io/atomic_file: WriteOwnedFile, WhyNotReplaceableFile),
// as semap classify / detect write labels.csv and detections.csv: a file is
// replaced only while its hidden marker vouches that it is the unchanged
// output of the same command. A refused file is never touched.
#include <gtest/gtest.h>

#include <filesystem>

#include "semap/base/error.hpp"
#include "semap/io/atomic_file.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

std::string Marker(const std::string& path) {
  return (fs::path(path).parent_path() / ("." + fs::path(path).filename().string() + ".semap-output")).string();
}

/// The flag of the UsageError WriteOwnedFile throws ("" when it writes).
std::string RefusedFlag(const std::string& path, const std::string& command, const std::string& text,
                        const std::string& flag = "--out") {
  try {
    WriteOwnedFile(path, command, text, flag);
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    return e.field();
  }
  return "";
}

TEST(NetworkOwnedFile, ANewFileIsWrittenWithItsMarkerAndMayBeRewritten) {
  test::TempDir dir("network_owned_new");
  const std::string path = dir / "labels.csv";
  EXPECT_EQ(WhyNotReplaceableFile(path, "classify"), "");
  WriteOwnedFile(path, "classify", "timestamp,a\n1.0,1\n");
  EXPECT_EQ(test::ReadText(path), "timestamp,a\n1.0,1\n");
  EXPECT_TRUE(fs::is_regular_file(Marker(path)));
  EXPECT_EQ(WhyNotReplaceableFile(path, "classify"), "");
  WriteOwnedFile(path, "classify", "timestamp,b\n2.0,1\n");
  EXPECT_EQ(test::ReadText(path), "timestamp,b\n2.0,1\n");
  EXPECT_EQ(WhyNotReplaceableFile(path, "classify"), "");
  // Only the file and its marker: no temporary file left.
  EXPECT_EQ(test::FileContents(dir.path().string()).size(), 2u);
}

TEST(NetworkOwnedFile, AUserFileIsRefusedAndLeftAsItWas) {
  test::TempDir dir("network_owned_user");
  const std::string path = dir / "labels.csv";
  test::WriteText(path, "mine\n");
  EXPECT_NE(WhyNotReplaceableFile(path, "classify"), "");
  EXPECT_EQ(RefusedFlag(path, "classify", "theirs\n", "--labels-out"), "--labels-out");
  EXPECT_EQ(test::ReadText(path), "mine\n");
  EXPECT_FALSE(fs::exists(Marker(path)));
}

TEST(NetworkOwnedFile, AFileEditedAfterSemapWroteItIsRefused) {
  test::TempDir dir("network_owned_edited");
  const std::string path = dir / "labels.csv";
  WriteOwnedFile(path, "classify", "timestamp,a\n1.0,1\n");
  test::WriteText(path, "timestamp,a\n1.0,0\n");  // same size, one byte changed
  EXPECT_NE(WhyNotReplaceableFile(path, "classify"), "");
  EXPECT_EQ(RefusedFlag(path, "classify", "new\n"), "--out");
  EXPECT_EQ(test::ReadText(path), "timestamp,a\n1.0,0\n");
  test::WriteText(path, "timestamp,a\n1.0,1\nmore\n");  // appended to
  EXPECT_EQ(RefusedFlag(path, "classify", "new\n"), "--out");
}

TEST(NetworkOwnedFile, AnotherCommandsFileIsRefused) {
  test::TempDir dir("network_owned_other");
  const std::string path = dir / "out.csv";
  WriteOwnedFile(path, "detect", "timestamp,label,score,x_min,y_min,x_max,y_max\n");
  EXPECT_EQ(WhyNotReplaceableFile(path, "detect"), "");
  EXPECT_NE(WhyNotReplaceableFile(path, "classify"), "");
  EXPECT_EQ(RefusedFlag(path, "classify", "timestamp,a\n"), "--out");
  EXPECT_EQ(test::ReadText(path), "timestamp,label,score,x_min,y_min,x_max,y_max\n");
}

TEST(NetworkOwnedFile, ADirectoryOrALinkInItsPlaceIsRefused) {
  test::TempDir dir("network_owned_kinds");
  const std::string folder = dir / "labels.csv";
  fs::create_directories(folder);
  EXPECT_EQ(RefusedFlag(folder, "classify", "x\n"), "--out");
  EXPECT_TRUE(fs::is_directory(folder));
  // A link to a semap output is not that output: its target stays untouched.
  const std::string target = dir / "target.csv", link = dir / "link.csv";
  WriteOwnedFile(target, "classify", "old\n");
  fs::create_symlink(target, link);
  EXPECT_EQ(RefusedFlag(link, "classify", "new\n"), "--out");
  EXPECT_EQ(test::ReadText(target), "old\n");
  EXPECT_TRUE(fs::is_symlink(link));
}

}  // namespace
}  // namespace semap
