// Determinism: the same input and configuration give byte-identical output
// files, run after run and with 1 or 2 threads. Only the timings may differ
// (summary.json's time_ms and frames_per_s, registration.csv's elapsed_ms),
// and config.ini and summary.json record the --out and --threads given.
#include <gtest/gtest.h>

#include <filesystem>
#include <algorithm>
#include <map>
#include <sstream>
#include <vector>
#include <nlohmann/json.hpp>

#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

/// `text` without the lines that start with one of `prefixes`.
std::string WithoutLines(const std::string& text, const std::vector<std::string>& prefixes) {
  std::istringstream in(text);
  std::string kept;
  for (std::string line; std::getline(in, line);) {
    bool skip = false;
    for (const std::string& p : prefixes) skip = skip || line.rfind(p, 0) == 0;
    if (!skip) kept += line + "\n";
  }
  return kept;
}

/// `csv` without the column named `column`.
std::string WithoutColumn(const std::string& csv, const std::string& column) {
  std::istringstream in(csv);
  std::string kept, line;
  int drop = -1;
  for (int row = 0; std::getline(in, line); ++row) {
    std::vector<std::string> fields;
    std::stringstream cells(line);
    for (std::string f; std::getline(cells, f, ',');) fields.push_back(f);
    if (row == 0) drop = static_cast<int>(std::find(fields.begin(), fields.end(), column) - fields.begin());
    for (size_t i = 0; i < fields.size(); ++i) {
      if (static_cast<int>(i) != drop) kept += fields[i] + ",";
    }
    kept += "\n";
  }
  return kept;
}

/// Every file under `dir` (relative path -> bytes) without timings and
/// without the --out and --threads lines of the configuration.
std::map<std::string, std::string> Contents(const std::string& dir) {
  const std::vector<std::string> run_lines = {"out = ", "threads = "};
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string relative = fs::relative(entry.path(), dir).string();
    std::string bytes = test::ReadText(entry.path().string());
    if (relative == "summary.json") {
      auto summary = nlohmann::json::parse(bytes);
      summary.erase("time_ms");
      summary.erase("frames_per_s");
      summary["config"].erase("threads");
      summary["config"]["config_ini"] = WithoutLines(summary["config"]["config_ini"], run_lines);
      bytes = summary.dump(2);
    } else if (relative == "config.ini") {
      bytes = WithoutLines(bytes, run_lines);
    } else if (relative == "registration.csv") {
      bytes = WithoutColumn(bytes, "elapsed_ms");
    }
    files[relative] = bytes;
  }
  return files;
}

void ExpectIdentical(const std::string& a, const std::string& b) {
  const auto first = Contents(a), second = Contents(b);
  ASSERT_EQ(first.size(), second.size());
  ASSERT_GT(first.size(), 8u);
  for (const auto& [name, bytes] : first) {
    ASSERT_TRUE(second.count(name)) << name;
    EXPECT_TRUE(second.at(name) == bytes) << name << " differs between " << a << " and " << b;
  }
}

class Determinism : public ::testing::TestWithParam<const char*> {};

TEST_P(Determinism, SameInputSameBytesWithOneOrTwoThreads) {
  test::TempDir dir("determinism");
  const std::string seq = dir / "seq";
  std::string err;
  ASSERT_EQ(test::RunSemap("synth " + seq + " --trajectory walk --frames 12 --size 160x120 -q", nullptr, &err), 0)
      << err;
  const std::string args = std::string("map ") + seq + " -q " + GetParam() + " --out ";
  ASSERT_EQ(test::RunSemap(args + (dir / "a") + " --threads 2", nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap(args + (dir / "b") + " --threads 2", nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap(args + (dir / "c") + " --threads 1", nullptr, &err), 0) << err;
  ExpectIdentical(dir / "a", dir / "b");
  ExpectIdentical(dir / "a", dir / "c");
}

INSTANTIATE_TEST_SUITE_P(Methods, Determinism,
                         ::testing::Values("--poses groundtruth", "--poses icp",
                                           "--method posts --poses groundtruth"));

}  // namespace
}  // namespace semap
