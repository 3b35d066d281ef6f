// Kill tests through the real binary: `semap map` killed at random moments
// (SIGKILL, SIGINT, SIGTERM) never leaves a half-written result or debris,
// and a re-run gives byte-identical outputs (timings aside).
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "test_util.hpp"

extern char** environ;

namespace semap {
namespace {

namespace fs = std::filesystem;

const char* const kArgs = " --poses groundtruth -q --stride 3 --voxel 0.03";

pid_t Start(const std::string& out) {
  const std::string sample = std::string(SEMAP_SOURCE_DIR) + "/data/sample";
  const std::string cmd = std::string("exec ") + SEMAP_BINARY + " map " + sample + " --out " + out + kArgs +
                          " > /dev/null 2>&1";
  const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  EXPECT_EQ(waitpid(pid, &status, 0), pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// Every file of a result with its content; summary.json without timings.
std::map<std::string, std::string> Result(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = e.path().lexically_relative(dir).string();
    std::string text = test::ReadText(e.path().string());
    if (rel == "summary.json") {
      auto summary = nlohmann::json::parse(text);
      summary.erase("time_ms");
      summary.erase("frames_per_s");
      text = summary.dump();
    }
    files[rel] = text;
  }
  return files;
}

/// The files that differ between two results (names only: they are large).
std::vector<std::string> Differences(const std::map<std::string, std::string>& a,
                                     const std::map<std::string, std::string>& b) {
  std::vector<std::string> names;
  for (const auto& [name, text] : a) {
    if (!b.count(name) || b.at(name) != text) names.push_back(name);
  }
  for (const auto& [name, text] : b) {
    if (!a.count(name)) names.push_back(name);
  }
  return names;
}

/// Names in `dir` other than `keep`: debris of a run.
std::vector<std::string> Debris(const fs::path& dir, const std::string& keep) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename() != keep) names.push_back(e.path().filename().string());
  }
  return names;
}

double SecondsOfOneRun(const std::string& out) {
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(Wait(Start(out)), 0);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(Kill, SigkillAtTwentyRandomMomentsThenReRunGivesTheSameResult) {
  test::TempDir dir("kill9");
  const std::string out = dir / "runs/out";  // config.ini names it: one path for all runs
  fs::create_directories(dir / "runs");
  const double run_s = SecondsOfOneRun(out);
  const auto expected = Result(out);
  ASSERT_GT(expected.size(), 10u);
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> moment(0.0, 1.1 * run_s);
  int killed_mid_run = 0;
  for (int i = 0; i < 20; ++i) {
    SCOPED_TRACE("kill " + std::to_string(i));
    const pid_t pid = Start(out);
    std::this_thread::sleep_for(std::chrono::duration<double>(moment(rng)));
    ::kill(pid, SIGKILL);
    killed_mid_run += Wait(pid) == 128 + SIGKILL;
    // Whatever the moment, the directory holds a whole result (the previous
    // or the new one, which are the same), never a mix; the re-run removes
    // what the dead run left.
    const auto now = Result(out);
    EXPECT_EQ(Differences(now, expected), std::vector<std::string>{}) << "a half-written result after the kill";
    ASSERT_EQ(Wait(Start(out)), 0);
    EXPECT_EQ(Differences(Result(out), expected), std::vector<std::string>{}) << "the re-run differs";
    EXPECT_EQ(Debris(dir / "runs", "out"), std::vector<std::string>{});
  }
  EXPECT_GE(killed_mid_run, 10) << "most kills should land while the run is going";
}

TEST(Kill, SigintAndSigtermStopCleanlyWithTheirExitCodes) {
  test::TempDir dir("kill_int");
  const std::string out = dir / "runs/out";
  fs::create_directories(dir / "runs");
  const double run_s = SecondsOfOneRun(out);
  const auto expected = Result(out);
  std::mt19937 rng(1216);
  std::uniform_real_distribution<double> moment(0.05, run_s);
  int interrupted = 0;
  for (int i = 0; i < 20; ++i) {
    const int signal = i % 2 ? SIGTERM : SIGINT;
    SCOPED_TRACE(std::string(signal == SIGINT ? "SIGINT " : "SIGTERM ") + std::to_string(i));
    const pid_t pid = Start(out);
    std::this_thread::sleep_for(std::chrono::duration<double>(moment(rng)));
    ::kill(pid, signal);
    const int code = Wait(pid);
    // 130 / 143 when the signal stopped the run; 0 if it had finished.
    EXPECT_TRUE(code == 128 + signal || code == 0) << "exit code " << code;
    interrupted += code == 128 + signal;
    EXPECT_EQ(Differences(Result(out), expected), std::vector<std::string>{}) << "the previous result was not kept whole";
    EXPECT_EQ(Debris(dir / "runs", "out"), std::vector<std::string>{}) << "the interrupted run left debris";
  }
  EXPECT_GE(interrupted, 10);
}

}  // namespace
}  // namespace semap
