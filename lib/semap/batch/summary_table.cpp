#include "semap/batch/summary_table.hpp"

#include <cstdio>
#include <set>

#include "semap/base/error.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/io/csv.hpp"

namespace semap {

namespace {

constexpr const char* kOwner = "batch";

std::string Fixed(const std::optional<double>& value, int digits) {
  if (!value) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, *value);
  return buf;
}

template <typename T>
std::string Lookup(const std::vector<std::pair<std::string, T>>& items, const std::string& key, int digits) {
  for (const auto& [name, value] : items) {
    if (name == key) return Fixed(static_cast<double>(value), digits);
  }
  return "";
}

/// A Markdown cell: '|' escaped, line breaks as spaces.
std::string MarkdownCell(std::string text) {
  std::string cell;
  for (char c : text) {
    if (c == '|') cell += "\\|";
    else if (c == '\n' || c == '\r') cell += ' ';
    else cell += c;
  }
  return cell;
}

}  // namespace

SummaryTable MakeSummaryTable(const std::vector<RunResult>& runs) {
  std::set<std::string> classes, labels;
  for (const RunResult& r : runs) {
    for (const auto& item : r.iou_per_class) classes.insert(item.first);
    for (const auto& item : r.objects_per_label) labels.insert(item.first);
  }
  SummaryTable table;
  table.columns = {"index", "line", "sequence", "output", "status", "error", "frames", "seconds",
                   "frames_per_s", "ate_rmse_m", "mean_iou"};
  for (const std::string& c : classes) table.columns.push_back("iou_" + c);
  for (const std::string& l : labels) table.columns.push_back("objects_" + l);
  for (const RunResult& r : runs) {
    std::vector<std::string> row = {std::to_string(r.index),
                                    r.line > 0 ? std::to_string(r.line) : "",
                                    r.sequence,
                                    r.output,
                                    r.ok ? "ok" : "failed",
                                    r.error,
                                    r.frames ? std::to_string(*r.frames) : "",
                                    Fixed(r.seconds, 2),
                                    Fixed(r.frames_per_s, 1),
                                    Fixed(r.ate_rmse_m, 4),
                                    Fixed(r.mean_iou, 3)};
    for (const std::string& c : classes) row.push_back(Lookup(r.iou_per_class, c, 3));
    // A finished run without an instance of a label found none of it.
    for (const std::string& l : labels) {
      const std::string n = Lookup(r.objects_per_label, l, 0);
      row.push_back(!n.empty() || !r.ok || r.objects_per_label.empty() ? n : "0");
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::string SummaryCsv(const SummaryTable& table) {
  std::string text;
  const auto line = [&](const std::vector<std::string>& cells) {
    for (size_t i = 0; i < cells.size(); ++i) text += (i ? "," : "") + CsvField(cells[i]);
    text += "\n";
  };
  line(table.columns);
  for (const auto& row : table.rows) line(row);
  return text;
}

std::string SummaryMarkdown(const SummaryTable& table) {
  std::string text;
  const auto line = [&](const std::vector<std::string>& cells) {
    text += "|";
    for (const std::string& cell : cells) text += " " + MarkdownCell(cell) + " |";
    text += "\n";
  };
  line(table.columns);
  text += "|";
  for (size_t i = 0; i < table.columns.size(); ++i) text += "---|";
  text += "\n";
  for (const auto& row : table.rows) line(row);
  return text;
}

std::string MarkdownPath(const std::string& path) { return path + ".md"; }

std::string WhyNotWritable(const std::string& path) {
  for (const std::string& file : {path, MarkdownPath(path)}) {
    const std::string why = WhyNotReplaceableFile(file, kOwner);
    if (!why.empty()) return why;
  }
  return "";
}

void WriteSummary(const std::string& path, const SummaryTable& table) {
  for (const std::string& file : {path, MarkdownPath(path)}) RequireReplaceableFile(file, kOwner, "--summary");
  WriteOwnedFile(path, kOwner, SummaryCsv(table), "--summary");
  WriteOwnedFile(MarkdownPath(path), kOwner, SummaryMarkdown(table), "--summary");
}

}  // namespace semap
