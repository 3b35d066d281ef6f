// The summary table of a batch: one row per run, as CSV (csv.hpp's quoting)
// and as a Markdown twin. Columns: index, line, sequence, output, status
// (ok | failed), error, frames, seconds, frames_per_s, ate_rmse_m, mean_iou,
// then iou_<class> for every ground-truth class and objects_<label> for every
// object label any row has (sorted by name). A value a row does not have is
// an empty cell.
#pragma once

#include <string>
#include <vector>

#include "semap/batch/run_result.hpp"

namespace semap {

struct SummaryTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  ///< one cell per column
};

SummaryTable MakeSummaryTable(const std::vector<RunResult>& runs);

std::string SummaryCsv(const SummaryTable& table);
std::string SummaryMarkdown(const SummaryTable& table);

/// The Markdown twin of summary `path`: path + ".md".
std::string MarkdownPath(const std::string& path);

/// Why `path` or its twin may not be written ("" = both may): a file semap
/// batch did not write is never replaced (atomic_file.hpp's owned files).
std::string WhyNotWritable(const std::string& path);

/// Writes the CSV to `path` and the Markdown to MarkdownPath(path), each
/// atomically as an owned file. Throws UsageError("--summary") when
/// WhyNotWritable says no, Error on a failed write.
void WriteSummary(const std::string& path, const SummaryTable& table);

}  // namespace semap
