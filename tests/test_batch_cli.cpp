// semap batch through the real binary on tiny generated sequences: runs in
// parallel past a broken sequence, --only, --print-commands run by GNU
// parallel and gathered by --collect (the same table), --collect with a
// missing and a partial output, the summary's columns with ground truth, the
// Slurm array script run as a task would run it, and never writing over a
// file of the user's.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <sstream>
#include <thread>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "semap/io/object_records.hpp"
#include "support/batch_runs.hpp"

extern char** environ;

namespace semap {
namespace {

namespace fs = std::filesystem;

using test::Column;
using test::ReadTable;
using test::WithoutTimings;
using test::WriteBatch;
const char* const kFlags = test::kBatchFlags;

TEST(BatchCli, OneBrokenSequenceTheOthersCompleteAndTheTableNamesIt) {
  test::TempDir dir("batch_broken");
  const std::string manifest = WriteBatch(dir.path().string(), 6, 4);
  std::string out, err;
  EXPECT_EQ(test::RunSemap("batch " + manifest + " -j 2 -q --summary " + dir / "sum.csv", &out, &err), 1) << err;
  EXPECT_NE(err.find("line 6 (seq4): "), std::string::npos) << err;
  EXPECT_NE(err.find("labels.csv"), std::string::npos) << err;
  EXPECT_NE(out.find("6 runs: 5 ok, 1 failed"), std::string::npos) << out;
  const auto table = ReadTable(dir / "sum.csv");
  ASSERT_EQ(table.size(), 7u);
  const size_t status = Column(table, "status"), error = Column(table, "error"), frames = Column(table, "frames");
  for (int k = 1; k <= 6; ++k) {
    EXPECT_EQ(table[k][Column(table, "sequence")], "seq" + std::to_string(k));
    EXPECT_EQ(table[k][status], k == 4 ? "failed" : "ok") << k;
    EXPECT_EQ(table[k][frames], k == 4 ? "" : "4") << k;
    EXPECT_EQ(fs::exists(dir / ("out/seq" + std::to_string(k) + "/summary.json")), k != 4) << k;
  }
  EXPECT_NE(table[4][error].find("labels.csv"), std::string::npos) << table[4][error];
  EXPECT_NE(test::ReadText(dir / "sum.csv.md").find("| failed |"), std::string::npos);
  // The summary is semap's: a second batch replaces it; a user's file is never written over.
  EXPECT_EQ(test::RunSemap("batch " + manifest + " -q --only 1 --summary " + dir / "sum.csv", &out, &err), 0) << err;
  EXPECT_EQ(ReadTable(dir / "sum.csv").size(), 2u);
  test::WriteText(dir / "mine.csv", "my notes\n");
  EXPECT_EQ(test::RunSemap("batch " + manifest + " -q --only 1 --summary " + dir / "mine.csv", &out, &err), 2);
  EXPECT_NE(err.find("--summary"), std::string::npos) << err;
  EXPECT_EQ(test::ReadText(dir / "mine.csv"), "my notes\n");
}

TEST(BatchCli, OnlyRunsOneLineAndOutOfRangeIsAUsageError) {
  test::TempDir dir("batch_only");
  const std::string manifest = WriteBatch(dir.path().string(), 3);
  std::string out, err;
  EXPECT_EQ(test::RunSemap("batch " + manifest + " --only 2", &out, &err), 0) << err;
  EXPECT_TRUE(fs::exists(dir / "out/seq2/summary.json"));
  EXPECT_FALSE(fs::exists(dir / "out/seq1"));
  EXPECT_FALSE(fs::exists(dir / "out/seq3"));
  for (const char* k : {"0", "4", "-1"}) {
    EXPECT_EQ(test::RunSemap("batch " + manifest + " --only " + k, &out, &err), 2) << k;
    EXPECT_NE(err.find("--only"), std::string::npos) << err;
    EXPECT_NE(err.find("(1..3)"), std::string::npos) << err;
  }
  // A bad manifest line is named by file and line, before anything runs.
  test::WriteText(dir / "bad.txt", "seq1 out/x\nseq2\n");
  EXPECT_EQ(test::RunSemap("batch " + dir / "bad.txt", &out, &err), 1);
  EXPECT_NE(err.find("bad.txt:2: "), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "out/x"));
}

/// The --threads a finished run recorded in its summary.json.
int RunThreads(const std::string& out) {
  return nlohmann::json::parse(test::ReadText(out + "/summary.json"))["config"]["threads"].get<int>();
}

TEST(BatchCli, RunsAtOnceBeyondHalfTheCoresShareTheCores) {
  // Three runs with -j 3: on up to 5 cores that is more than half of them,
  // so each run gets cores / 3 threads (at least 1) unless its line sets
  // --threads; -j 1 leaves every run its own default.
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (cores / 2 >= 3) GTEST_SKIP() << cores << " cores: three runs at once do not exceed half of them";
  test::TempDir dir("batch_threads");
  WriteBatch(dir.path().string(), 3);
  test::WriteText(dir / "runs.txt", test::ReadText(dir / "runs.txt") + "seq1 out/own" + kFlags +
                                        " --threads 3\n");
  std::string out, err;
  ASSERT_EQ(test::RunSemap("batch " + dir / "runs.txt" + " -j 3 -q", &out, &err), 0) << err;
  for (const char* run : {"seq1", "seq2", "seq3"}) EXPECT_EQ(RunThreads(dir / ("out/" + std::string(run))), std::max(1, cores / 3));
  EXPECT_EQ(RunThreads(dir / "out/own"), 3);
  fs::remove_all(dir / "out");
  ASSERT_EQ(test::RunSemap("batch " + dir / "runs.txt" + " -j 1 -q", &out, &err), 0) << err;
  const int default_threads = RunThreads(dir / "out/seq1");
  EXPECT_EQ(RunThreads(dir / "out/seq2"), default_threads);
  EXPECT_GE(default_threads, 1);
}

TEST(BatchCli, CollectMarksMissingAndPartialOutputsFailed) {
  test::TempDir dir("batch_collect");
  const std::string manifest = WriteBatch(dir.path().string(), 4);
  std::string out, err;
  ASSERT_EQ(test::RunSemap("batch " + manifest + " -j 2 -q --summary " + dir / "ran.csv", &out, &err), 0) << err;
  // Gathered again from the outputs alone: the very same table.
  ASSERT_EQ(test::RunSemap("batch " + manifest + " --collect --summary " + dir / "again.csv", &out, &err), 0) << err;
  EXPECT_EQ(test::ReadText(dir / "again.csv"), test::ReadText(dir / "ran.csv"));
  EXPECT_EQ(test::ReadText(dir / "again.csv.md"), test::ReadText(dir / "ran.csv.md"));

  fs::remove_all(dir / "out/seq2");                        // never ran
  fs::remove(dir / "out/seq3/map.pcd");                    // a file of the result is gone
  fs::remove(dir / "out/seq4/.semap-output");              // the run never committed
  EXPECT_EQ(test::RunSemap("batch " + manifest + " --collect --summary " + dir / "collected.csv", &out, &err), 1);
  const auto table = ReadTable(dir / "collected.csv");
  ASSERT_EQ(table.size(), 5u);
  const size_t status = Column(table, "status"), error = Column(table, "error");
  EXPECT_EQ(table[1][status], "ok");
  EXPECT_EQ(table[2][status], "failed");
  EXPECT_NE(table[2][error].find("missing"), std::string::npos) << table[2][error];
  EXPECT_EQ(table[3][status], "failed");
  EXPECT_NE(table[3][error].find("partial: map.pcd is missing"), std::string::npos) << table[3][error];
  EXPECT_EQ(table[4][status], "failed");
  EXPECT_NE(table[4][error].find("partial"), std::string::npos) << table[4][error];
  for (const char* line : {"line 4 (seq2)", "line 5 (seq3)", "line 6 (seq4)"}) {
    EXPECT_NE(err.find(line), std::string::npos) << err;
  }
  EXPECT_EQ(test::RunSemap("batch " + manifest + " --collect", &out, &err), 2);  // needs --summary
}

TEST(BatchCli, GnuParallelOverPrintedCommandsThenCollectGivesTheBatchTable) {
  if (std::system("parallel --version > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "GNU parallel is not installed (apt-get install parallel)";
  }
  test::TempDir dir("batch parallel");  // a space in every path: the commands must be quoted
  const std::string manifest = WriteBatch(dir.path().string(), 3);
  test::WriteText(manifest, test::ReadText(manifest) + "seq1 \"out/it's seq 1\" --drop 'c'" + kFlags + "\n");
  const std::string quoted = "'" + manifest + "'";
  std::string out, err;
  ASSERT_EQ(test::RunSemap("batch " + quoted + " -j 2 -q --summary '" + dir / "batch.csv" + "'", &out, &err), 0)
      << err;
  const auto batch = ReadTable(dir / "batch.csv");
  fs::remove_all(dir / "out");
  ASSERT_EQ(test::RunSemap("batch " + quoted + " --print-commands", &out, &err), 0) << err;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 4);
  EXPECT_NE(out.find(" map "), std::string::npos);
  EXPECT_NE(out.find("/out/it'\\''s seq 1'"), std::string::npos) << out;
  test::WriteText(dir / "commands.txt", out);
  ASSERT_EQ(std::system(("parallel -j 2 --halt now,fail=1 < '" + dir / "commands.txt" + "'").c_str()), 0);
  ASSERT_EQ(test::RunSemap("batch " + quoted + " --collect --summary '" + dir / "collected.csv" + "'", &out, &err), 0)
      << err;
  const auto collected = ReadTable(dir / "collected.csv");
  EXPECT_EQ(WithoutTimings(collected), WithoutTimings(batch));
  EXPECT_EQ(collected.size(), 5u);
  EXPECT_EQ(collected[4][Column(collected, "output")], "out/it's seq 1");
  EXPECT_EQ(collected[4][Column(collected, "status")], "ok");
}

TEST(BatchCli, SummaryColumnsWithGroundTruthAndObjects) {
  test::TempDir dir("batch_gt");
  std::string out, err;
  ASSERT_EQ(test::RunSemap("synth " + dir / "room" + " --frames 4 --size 96x72 -q", &out, &err), 0) << err;
  test::WriteTinySequence(dir / "tiny", 4);
  test::WriteText(dir / "runs.txt", std::string("room out/room") + kFlags + "\ntiny out/tiny" + kFlags + "\n");
  ASSERT_EQ(test::RunSemap("batch " + dir / "runs.txt" + " -q --summary " + dir / "sum.csv", &out, &err), 0) << err;
  const auto table = ReadTable(dir / "sum.csv");
  ASSERT_EQ(table.size(), 3u);
  const std::vector<std::string> first = {"index", "line", "sequence", "output", "status", "error", "frames",
                                          "seconds", "frames_per_s", "ate_rmse_m", "mean_iou"};
  ASSERT_GE(table[0].size(), first.size());
  EXPECT_EQ(std::vector<std::string>(table[0].begin(), table[0].begin() + 11), first);
  bool iou_column = false, objects_column = false;
  for (const std::string& c : table[0]) {
    iou_column = iou_column || c.rfind("iou_", 0) == 0;
    objects_column = objects_column || c.rfind("objects_", 0) == 0;
  }
  EXPECT_TRUE(iou_column);
  const auto& room = table[1];
  const auto& tiny = table[2];
  EXPECT_EQ(room[Column(table, "status")], "ok");
  EXPECT_EQ(room[Column(table, "frames")], "4");
  EXPECT_GT(std::stod(room[Column(table, "frames_per_s")]), 0.0);
  EXPECT_GE(std::stod(room[Column(table, "seconds")]), 0.0);
  EXPECT_NEAR(std::stod(room[Column(table, "ate_rmse_m")]), 0.0, 1e-6);  // ground-truth poses
  const double iou = std::stod(room[Column(table, "mean_iou")]);
  EXPECT_GT(iou, 0.0);
  EXPECT_LE(iou, 1.0);
  EXPECT_EQ(tiny[Column(table, "status")], "ok");
  EXPECT_EQ(tiny[Column(table, "mean_iou")], "");  // no ground truth in the tiny sequence
  // Objects per label: objects.json's counts.
  std::map<std::string, int> objects;
  for (const char* run : {"room", "tiny"}) {
    if (!fs::exists(dir / ("out/" + std::string(run) + "/objects.json"))) continue;
    for (const ObjectRecord& o : ReadObjectsJson(dir / ("out/" + std::string(run) + "/objects.json"))) {
      objects[o.label] += 1;
    }
  }
  EXPECT_EQ(objects_column, !objects.empty());
  for (const auto& [label, n] : objects) {
    const size_t c = Column(table, "objects_" + label);
    ASSERT_LT(c, table[0].size()) << label;
    EXPECT_EQ(std::stoi(room[c].empty() ? "0" : room[c]) + std::stoi(tiny[c].empty() ? "0" : tiny[c]), n) << label;
  }
}

TEST(BatchCli, SlurmArrayScriptRunsItsTaskLine) {
  const std::string script = std::string(SEMAP_SOURCE_DIR) + "/scripts/slurm/semap-array.sbatch";
  ASSERT_TRUE(fs::exists(script));
  ASSERT_EQ(std::system(("bash -n " + script).c_str()), 0);
  test::TempDir dir("batch_slurm");
  const std::string manifest = WriteBatch(dir.path().string(), 2);
  // As Slurm starts a task of the array: SLURM_ARRAY_TASK_ID set, SEMAP the binary.
  const std::string run = "cd '" + dir.path().string() + "' && SEMAP=" + SEMAP_BINARY +
                          " SLURM_ARRAY_TASK_ID=2 bash " + script + " " + manifest + " > task.log 2>&1";
  EXPECT_EQ(std::system(run.c_str()), 0) << test::ReadText(dir / "task.log");
  EXPECT_TRUE(fs::exists(dir / "out/seq2/summary.json"));
  EXPECT_FALSE(fs::exists(dir / "out/seq1"));
  // Without a task id the script refuses to guess.
  const std::string bare = "SEMAP=" + std::string(SEMAP_BINARY) + " bash " + script + " " + manifest + " > /dev/null 2>&1";
  EXPECT_NE(std::system(("env -u SLURM_ARRAY_TASK_ID " + bare).c_str()), 0);
}

/// A synthetic walk of `frames` frames and a manifest of three runs of it
/// (out/a, out/b, out/c) in `dir`; returns the manifest's path.
std::string WriteWalkBatch(const test::TempDir& dir, int frames) {
  std::string out, err;
  EXPECT_EQ(test::RunSemap("synth " + dir / "walk" + " --trajectory walk --frames " + std::to_string(frames) +
                               " --size 160x120 -q", &out, &err), 0) << err;
  test::WriteText(dir / "runs.txt", "walk out/a -q\nwalk out/b -q\nwalk out/c -q\n");
  return dir / "runs.txt";
}

/// Starts `binary` batch MANIFEST -j JOBS -q in the background; returns its pid.
pid_t StartBatch(const std::string& binary, const std::string& manifest, const char* jobs) {
  const char* argv[] = {binary.c_str(), "batch", manifest.c_str(), "-j", jobs, "-q", nullptr};
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, binary.c_str(), nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  return pid;
}

TEST(BatchCli, SigtermStopsTheRunningChildrenAndLeavesNothingHalfWritten) {
  test::TempDir dir("batch_sigterm");
  const pid_t pid = StartBatch(SEMAP_BINARY, WriteWalkBatch(dir, 120), "2");
  ASSERT_GT(pid, 0);
  // Wait until both children write their staging directories.
  const auto staging = [&] {
    int n = 0;
    if (fs::exists(dir / "out")) {
      for (const auto& e : fs::directory_iterator(dir / "out")) n += e.path().string().find(".partial-") != std::string::npos;
    }
    return n;
  };
  for (int i = 0; i < 200 && staging() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(staging(), 2);
  std::vector<pid_t> children;
  std::istringstream list(test::ReadText("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children"));
  for (pid_t child; list >> child;) children.push_back(child);
  EXPECT_EQ(children.size(), 2u);
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  for (const pid_t child : children) EXPECT_NE(::kill(child, 0), 0) << "child " << child << " still runs";
  // The stopped runs wrote nothing and left no staging behind; the third never started.
  std::vector<std::string> left;
  if (fs::exists(dir / "out")) {
    for (const auto& e : fs::directory_iterator(dir / "out")) left.push_back(e.path().filename().string());
  }
  EXPECT_TRUE(left.empty()) << left.size() << " entries left, the first " << (left.empty() ? "" : left.front());
}

TEST(BatchCli, TheChildrenRunTheBatchsOwnBinaryEvenWhenItsFileIsReplaced) {
  test::TempDir dir("batch_rebuilt");
  const std::string manifest = WriteWalkBatch(dir, 30), copy = dir / "semap";
  fs::copy_file(SEMAP_BINARY, copy);
  const pid_t pid = StartBatch(copy, manifest, "1");
  ASSERT_GT(pid, 0);
  for (int i = 0; i < 500 && !fs::exists(dir / "out"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  // As a rebuild does: the file is removed and another one takes its name.
  fs::remove(copy);
  test::WriteText(copy, "#!/bin/sh\nexit 3\n");
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  for (const char* run : {"a", "b", "c"}) EXPECT_TRUE(fs::exists(dir / ("out/" + std::string(run) + "/summary.json"))) << run;
}

}  // namespace
}  // namespace semap
