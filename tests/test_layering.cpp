// The library's layering: every #include "semap/<subsystem>/..." in
// lib/semap/<subsystem>/ names the subsystem itself or one below it, as
// lib/CMakeLists.txt links them (base <- io <- registration <- mapping <-
// grid; mapping <- objects; io <- plots <- mapping; io <- network; io <- eval; io <- synth;
// eval <- batch). A lower subsystem including a higher one
// fails here before it can become a link cycle.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

namespace semap {
namespace {

namespace fs = std::filesystem;

const std::map<std::string, std::set<std::string>>& AllowedIncludes() {
  static const std::map<std::string, std::set<std::string>> kAllowed = {
      {"base", {"base"}},
      {"io", {"base", "io"}},
      {"registration", {"base", "io", "registration"}},
      {"plots", {"base", "io", "plots"}},
      {"mapping", {"base", "io", "registration", "plots", "mapping"}},
      {"grid", {"base", "io", "registration", "plots", "mapping", "grid"}},
      {"objects", {"base", "io", "registration", "plots", "mapping", "objects"}},
      {"network", {"base", "io", "network"}},
      {"eval", {"base", "io", "eval"}},
      {"synth", {"base", "io", "synth"}},
      {"batch", {"base", "io", "eval", "batch"}},
  };
  return kAllowed;
}

TEST(Layering, EverySubsystemIncludesOnlyItselfAndWhatLiesBelow) {
  const fs::path root = fs::path(SEMAP_SOURCE_DIR) / "lib" / "semap";
  const std::regex include(R"re(^\s*#\s*include\s+"semap/([a-z_]+)/[^"]+")re");
  std::set<std::string> seen;
  int files = 0;
  for (const auto& folder : fs::directory_iterator(root)) {
    if (!folder.is_directory()) continue;
    const std::string subsystem = folder.path().filename().string();
    ASSERT_TRUE(AllowedIncludes().count(subsystem)) << "new subsystem " << subsystem << ": add it to the layering";
    seen.insert(subsystem);
    for (const auto& file : fs::directory_iterator(folder.path())) {
      const std::string ext = file.path().extension().string();
      if (ext != ".hpp" && ext != ".cpp") continue;
      ++files;
      std::ifstream in(file.path());
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        std::smatch m;
        if (!std::regex_search(line, m, include)) continue;
        EXPECT_TRUE(AllowedIncludes().at(subsystem).count(m[1].str()))
            << file.path().string() << ":" << n << " includes semap/" << m[1] << " (above " << subsystem << ")";
      }
    }
  }
  EXPECT_EQ(seen.size(), AllowedIncludes().size());
  EXPECT_GT(files, 40);
}

TEST(Layering, NoLibrarySourceFileIsOver500Lines) {
  const fs::path root = fs::path(SEMAP_SOURCE_DIR) / "lib" / "semap";
  for (const auto& file : fs::recursive_directory_iterator(root)) {
    if (!file.is_regular_file()) continue;
    std::ifstream in(file.path());
    int lines = 0;
    for (std::string line; std::getline(in, line);) ++lines;
    EXPECT_LE(lines, 500) << file.path().string();
  }
}

}  // namespace
}  // namespace semap
