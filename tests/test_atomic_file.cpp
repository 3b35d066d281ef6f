// Output ownership: a result is staged until Commit(), replaces only a
// directory semap can prove it wrote, keeps clear of its inputs, keeps a
// symbolic link, fails fast beside a live run and removes a dead run's debris.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>

#include "semap/io/atomic_file.hpp"
#include "semap/base/error.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

size_t EntriesIn(const fs::path& dir) { return std::distance(fs::directory_iterator(dir), {}); }

void WriteResult(const std::string& dir, const std::string& command, const std::string& text) {
  OutputDir out(dir, {command});
  WriteTextAtomic(out.Path("a/b.txt"), text);
  WriteTextAtomic(out.Path("summary.json"), "{}");
  out.Commit();
}

TEST(OutputDir, StagedUntilCommitAndMarkedLast) {
  test::TempDir dir("outdir");
  {
    OutputDir out(dir / "result", {"map"});
    WriteTextAtomic(out.Path("a/b.txt"), "x");
    EXPECT_FALSE(fs::exists(dir / "result"));
    EXPECT_EQ(EntriesIn(dir.path()), 1u);  // the staging directory
  }  // not committed: nothing stays
  EXPECT_EQ(EntriesIn(dir.path()), 0u);
  WriteResult(dir / "result", "map", "one");
  EXPECT_EQ(test::ReadText(dir / "result/.semap-output"), "semap-output 1\ncommand map\nfile a/b.txt\nfile summary.json\n");
  WriteResult(dir / "result", "map", "two");  // its own result is replaced
  EXPECT_EQ(test::ReadText(dir / "result/a/b.txt"), "two");
  EXPECT_EQ(EntriesIn(dir.path()), 1u);  // no staging or old copy left
}

TEST(OutputDir, RefusesWhatItCannotProveItWrote) {
  test::TempDir dir("outdir_foreign");
  test::WriteText(dir / "foreign/file.txt", "keep me");
  test::WriteText(dir / "foreign/summary.json", "{}");  // looks like a result, is not marked
  EXPECT_THROW(OutputDir(dir / "foreign", {"map"}), UsageError);
  EXPECT_EQ(test::ReadText(dir / "foreign/file.txt"), "keep me");

  WriteResult(dir / "result", "map", "x");
  test::WriteText(dir / "result/notes.txt", "the user's");
  try {
    OutputDir out(dir / "result", {"map"});
    ADD_FAILURE() << "a result holding a user's file was accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("notes.txt, which semap did not write"), std::string::npos) << e.what();
  }
  fs::remove(dir / "result/notes.txt");
  EXPECT_THROW(OutputDir(dir / "result", {"synth"}), UsageError);  // another command's result
  test::WriteText(dir / "a_file", "x");
  EXPECT_THROW(OutputDir(dir / "a_file", {"map"}), UsageError);
  EXPECT_EQ(test::ReadText(dir / "a_file"), "x");
}

TEST(OutputDir, AUserFileAddedDuringTheRunStopsTheCommit) {
  test::TempDir dir("outdir_late");
  WriteResult(dir / "result", "map", "old");
  OutputDir out(dir / "result", {"map"});
  WriteTextAtomic(out.Path("a/b.txt"), "new");
  test::WriteText(dir / "result/late.txt", "the user's");
  EXPECT_THROW(out.Commit(), UsageError);
  EXPECT_EQ(test::ReadText(dir / "result/a/b.txt"), "old");
  EXPECT_EQ(test::ReadText(dir / "result/late.txt"), "the user's");
}

TEST(OutputDir, NestedResultsAreItsOwn) {
  test::TempDir dir("outdir_nested");
  WriteResult(dir / "map", "map", "x");
  WriteResult(dir / "map/grid", "grid", "y");
  WriteResult(dir / "map", "map", "z");  // the nested grid result goes with it
  EXPECT_EQ(test::ReadText(dir / "map/a/b.txt"), "z");
  EXPECT_FALSE(fs::exists(dir / "map/grid"));
  WriteResult(dir / "map/grid", "grid", "y");
  test::WriteText(dir / "map/grid/mine.txt", "the user's");
  EXPECT_THROW(OutputDir(dir / "map", {"map"}), UsageError);
}

TEST(OutputDir, KeepsClearOfItsInputs) {
  test::TempDir dir("outdir_inputs");
  const std::string seq = dir / "seq";
  test::WriteText(seq + "/rgb.txt", "1 a.png\n");
  const OutputRules rules{"map", "--out", {seq}, {dir / "labels.csv"}};
  for (const std::string& out : {seq, seq + "/out", dir.path().string(), seq + "/../seq", dir / "labels.csv"}) {
    SCOPED_TRACE(out);
    EXPECT_THROW(OutputDir(out, rules), UsageError);
  }
  EXPECT_EQ(test::ReadText(seq + "/rgb.txt"), "1 a.png\n");
  // A directory the command reads may hold its output, but not be it.
  WriteResult(dir / "map", "map", "x");
  const OutputRules grid{"grid", "--out", {}, {dir / "map"}};
  EXPECT_THROW(OutputDir(dir / "map", grid), UsageError);
  OutputDir inside(dir / "map/grid", grid);
  inside.Commit();
  EXPECT_TRUE(fs::exists(dir / "map/grid/.semap-output"));
}

TEST(OutputDir, ASymbolicLinkIsKept) {
  test::TempDir dir("outdir_link");
  WriteResult(dir / "target", "map", "old");
  fs::create_directory_symlink(dir / "target", dir / "link");
  WriteResult(dir / "link", "map", "new");
  EXPECT_TRUE(fs::is_symlink(dir / "link"));
  EXPECT_EQ(test::ReadText(dir / "target/a/b.txt"), "new");
  EXPECT_EQ(EntriesIn(dir.path()), 2u);
}

TEST(OutputDir, FailsFastBesideALiveRunAndRemovesADeadRunsDebris) {
  test::TempDir dir("outdir_runs");
  // A live run: its staging directory is locked.
  const std::string live = dir / "result.partial-999999";
  fs::create_directory(live);
  test::WriteText(live + "/.semap-partial", "semap-partial 1\n");
  const int fd = ::open(live.c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  try {
    OutputDir out(dir / "result", {"map"});
    ADD_FAILURE() << "a second run on the same directory was started";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("another semap run (pid 999999)"), std::string::npos) << e.what();
  }
  ::close(fd);  // the run dies: its lock goes with it
  // A dead run's staging (marked, or empty) is removed; a user's folder that
  // only looks like one is kept.
  fs::create_directory(dir / "result.partial-1");
  test::WriteText(dir / "result.partial-2/mine.txt", "the user's");
  {
    OutputDir out(dir / "result", {"map"});
    out.Commit();
  }
  EXPECT_FALSE(fs::exists(live));
  EXPECT_FALSE(fs::exists(dir / "result.partial-1"));
  EXPECT_EQ(test::ReadText(dir / "result.partial-2/mine.txt"), "the user's");
}

}  // namespace
}  // namespace semap
