// Helpers of the semap batch tests: manifests over tiny generated sequences
// and the summary table read back as cells.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "semap/io/csv.hpp"
#include "../test_util.hpp"

namespace semap::test {

/// The semap map flags of every tiny run: fast and quiet.
inline const char* const kBatchFlags = " --poses groundtruth --voxel 0.02 --no-plots -q";

/// `count` tiny sequences seq1.. under `root` and a manifest runs.txt over
/// them writing out/seqK (relative paths); returns its path. `broken`
/// (1-based, 0 = none) gets a labels.csv that does not parse.
inline std::string WriteBatch(const std::string& root, int count, int broken = 0) {
  std::string manifest = "# tiny sequences\n\n";
  for (int k = 1; k <= count; ++k) {
    const std::string name = "seq" + std::to_string(k);
    WriteTinySequence(root + "/" + name, 4);
    if (k == broken) WriteText(root + "/" + name + "/labels.csv", "timestamp,a,b\n1.0,not-a-number,0.5\n");
    manifest += name + " out/" + name + kBatchFlags + "\n";
  }
  WriteText(root + "/runs.txt", manifest);
  return root + "/runs.txt";
}

using Table = std::vector<std::vector<std::string>>;

inline Table ReadTable(const std::string& path) {
  Table rows;
  for (const CsvRecord& r : ParseCsv(ReadText(path))) rows.push_back(r.fields);
  return rows;
}

/// Index of column `name` (the header's size when absent).
inline size_t Column(const Table& table, const std::string& name) {
  const auto& header = table.at(0);
  return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
}

/// The table without its timing columns.
inline Table WithoutTimings(Table table) {
  for (const char* name : {"frames_per_s", "seconds"}) {
    const size_t c = Column(table, name);
    for (auto& row : table) row.erase(row.begin() + static_cast<std::ptrdiff_t>(c));
  }
  return table;
}

}  // namespace semap::test
