#include "semap/io/labels.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <numeric>
#include <set>
#include <unordered_map>

#include "semap/base/error.hpp"
#include "semap/io/io_settings.hpp"
#include "semap/base/text.hpp"
#include "semap/io/csv.hpp"

namespace semap {

namespace {

/// A probability of labels.csv in [0, 1] (up to 1e-4 above 1 is rounded).
float Probability(const std::string& path, const CsvRecord& record, size_t column, const std::string& name) {
  const std::string& text = record.fields[column];
  const std::string what = "probability of '" + name + "'";
  double p = 0;
  const NumberStatus status = ParseNumber(text, &p);
  if (status == NumberStatus::kNotFinite && std::isnan(p)) throw InputError(path, record.line, what + " is NaN");
  if (status == NumberStatus::kNotFinite) {
    throw InputError(path, record.line, what + (p < 0 ? " is negative" : " is above 1"));
  }
  if (status != NumberStatus::kOk) p = CsvNumber(path, record, column, what);  // throws
  if (p < 0) throw InputError(path, record.line, what + " is negative");
  if (p > 1.0 + 1e-4) throw InputError(path, record.line, what + " is above 1");
  return static_cast<float>(std::min(p, 1.0));
}

}  // namespace

void WriteLabelsCsv(std::ostream& out, const LabelTable& table) {
  out << "timestamp";
  for (const std::string& name : table.names) out << ',' << CsvField(name);
  out << '\n';
  char text[32];
  for (Eigen::Index r = 0; r < table.probabilities.rows(); ++r) {
    std::snprintf(text, sizeof text, "%.6f", table.timestamps[static_cast<size_t>(r)]);
    out << text;
    for (Eigen::Index c = 0; c < table.probabilities.cols(); ++c) {
      std::snprintf(text, sizeof text, ",%.6g", table.probabilities(r, c));
      out << text;
    }
    out << '\n';
  }
}

LabelTable ReadLabelsCsv(const std::string& path) {
  std::ifstream in = OpenText(path, "labels file");
  CsvReader reader(in, path);
  LabelTable table;
  CsvRecord record;
  bool header = false;
  std::vector<std::vector<float>> rows;
  while (reader.Next(record)) {
    const std::vector<std::string>& fields = record.fields;
    const int line_no = record.line;
    if (!header) {
      if (fields[0] != "timestamp") {
        throw InputError(path, line_no, "header must start with 'timestamp' (timestamp,<label 1>,...)");
      }
      if (fields.size() < 2) throw InputError(path, line_no, "header names no label");
      std::set<std::string> seen;
      for (size_t i = 1; i < fields.size(); ++i) {
        const std::string& name = fields[i];
        if (name.empty()) throw InputError(path, line_no, "label " + std::to_string(i) + " has an empty name");
        if (name.find_first_of("\r\n") != std::string::npos) {
          throw InputError(path, line_no, "label " + std::to_string(i) + " holds a line break");
        }
        if (!seen.insert(name).second) throw InputError(path, line_no, "label '" + Excerpt(name) + "' appears twice");
        table.names.push_back(name);
      }
      header = true;
      continue;
    }
    if (fields.size() != table.names.size() + 1) {
      throw InputError(path, line_no, "expected " + std::to_string(table.names.size() + 1) +
                                          " fields (timestamp and one per label), found " +
                                          std::to_string(fields.size()));
    }
    const double t = CsvNumber(path, record, 0, "timestamp");
    std::vector<float> row(table.names.size());
    for (size_t i = 1; i < fields.size(); ++i) row[i - 1] = Probability(path, record, i, Excerpt(table.names[i - 1]));
    if (!table.timestamps.empty() && t <= table.timestamps.back()) {
      throw InputError(path, line_no, "timestamps must increase");
    }
    table.timestamps.push_back(t);
    table.lines.push_back(line_no);
    rows.push_back(std::move(row));
  }
  if (!header) throw InputError(path, "file is empty (no header)");
  if (rows.empty()) throw InputError(path, "file has a header but no rows");
  table.probabilities.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(table.names.size()));
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t c = 0; c < rows[r].size(); ++c) table.probabilities(r, c) = rows[r][c];
  }
  return table;
}

namespace {

/// Index of the element of sorted `times` nearest to t within max_dt, or -1.
int Nearest(const std::vector<double>& times, double t, double max_dt) {
  const auto it = std::lower_bound(times.begin(), times.end(), t);
  int best = -1;
  double best_dt = max_dt;
  if (it != times.end() && *it - t <= best_dt) {
    best = static_cast<int>(it - times.begin());
    best_dt = *it - t;
  }
  if (it != times.begin() && t - *(it - 1) <= best_dt) best = static_cast<int>(it - 1 - times.begin());
  return best;
}

}  // namespace

LabelTable MatchLabelsToFrames(const LabelTable& table, const std::string& path,
                               const std::vector<double>& frame_times,
                               const std::vector<double>& known_times, double max_dt_s) {
  std::vector<double> sorted_known = known_times;
  std::sort(sorted_known.begin(), sorted_known.end());
  for (size_t r = 0; r < table.timestamps.size(); ++r) {
    if (Nearest(sorted_known, table.timestamps[r], max_dt_s) < 0) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.6f", table.timestamps[r]);
      throw InputError(path, table.lines[r], std::string("timestamp ") + buf +
                                                 " matches no color frame within " +
                                                 std::to_string(max_dt_s) + " s");
    }
  }
  LabelTable out;
  out.names = table.names;
  out.probabilities.resize(static_cast<Eigen::Index>(frame_times.size()), table.probabilities.cols());
  for (size_t f = 0; f < frame_times.size(); ++f) {
    const int r = Nearest(table.timestamps, frame_times[f], max_dt_s);
    if (r < 0) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.6f", frame_times[f]);
      throw InputError(path, std::string("no row for the frame at time ") + buf + " (within " +
                                 std::to_string(max_dt_s) + " s)");
    }
    out.timestamps.push_back(frame_times[f]);
    out.lines.push_back(table.lines[r]);
    out.probabilities.row(static_cast<Eigen::Index>(f)) = table.probabilities.row(r);
  }
  return out;
}

void Validate(const PreselectConfig& config) {
  PreselectConfig copy = config;  // the table binds to fields
  CheckSettings(Settings(copy));
}

Preselection Preselect(const LabelTable& table, const PreselectConfig& config) {
  Validate(config);
  const Eigen::Index n = table.probabilities.cols();
  std::unordered_map<std::string, int> column;
  for (Eigen::Index i = 0; i < n; ++i) column[table.names[i]] = static_cast<int>(i);
  auto lookup = [&](const std::string& name, const char* flag) {
    const auto it = column.find(name);
    if (it == column.end()) throw UsageError(flag, "'" + name + "' is not a label of labels.csv");
    return it->second;
  };
  const Eigen::VectorXd sums = table.probabilities.cast<double>().colwise().sum().transpose();
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  // Largest sum first; ties by column so the result is deterministic.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return sums[a] > sums[b]; });

  std::vector<char> selected(static_cast<size_t>(n), 0);
  for (int i = 0; i < std::min<int>(config.top_n, static_cast<int>(n)); ++i) selected[order[i]] = 1;
  for (const auto& name : config.keep) selected[lookup(name, "--keep")] = 1;
  for (const auto& name : config.drop) selected[lookup(name, "--drop")] = 0;
  // The hand-made lists of the paper's "remove irrelevant labels" step, as files.
  for (const auto& [path, keep] : {std::pair{config.keep_file, 1}, std::pair{config.drop_file, 0}}) {
    if (path.empty()) continue;
    std::ifstream in = OpenText(path, keep ? "keep file" : "drop file");
    std::string line;
    for (int line_no = 1; std::getline(in, line); ++line_no) {
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      const std::string name = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
      const auto it = column.find(name);
      if (it == column.end()) throw InputError(path, line_no, "'" + Excerpt(name) + "' is not a label of labels.csv");
      selected[it->second] = static_cast<char>(keep);
    }
  }
  // Drops win: a label dropped by flag stays dropped when a keep file names it.
  for (const auto& name : config.drop) selected[lookup(name, "--drop")] = 0;

  Preselection result;
  for (int c : order) {
    result.ranking.push_back({table.names[c], sums[c], selected[c] != 0});
    if (selected[c]) {
      result.selected.push_back(c);
      result.names.push_back(table.names[c]);
    }
  }
  const Eigen::Index rows = table.probabilities.rows();
  result.normalized.resize(rows, static_cast<Eigen::Index>(result.selected.size()));
  for (size_t k = 0; k < result.selected.size(); ++k) {
    result.normalized.col(static_cast<Eigen::Index>(k)) = table.probabilities.col(result.selected[k]);
  }
  for (Eigen::Index r = 0; r < rows; ++r) {
    const float sum = result.normalized.row(r).sum();
    if (sum > 0) result.normalized.row(r) /= sum;
  }
  return result;
}

namespace {

std::string AsciiLower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

constexpr size_t kMaxFileNameBytes = 100;

}  // namespace

std::string FileNameOf(const std::string& label) {
  std::string out;
  for (size_t i = 0; i < label.size() && out.size() < kMaxFileNameBytes;) {
    const char c = label[i];
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' || c == '_') {
      out += c;
      ++i;
    } else if (const size_t n = Utf8CharLength(label, i); n > 0) {
      if (out.size() + n > kMaxFileNameBytes) break;
      out += label.substr(i, n);
      i += n;
    } else {
      out += '_';
      ++i;
    }
  }
  if (out.empty()) out = "label";
  if (out[0] == '.') out[0] = '_';
  return out;
}

std::vector<std::string> LabelFileNames(const std::vector<std::string>& labels) {
  std::vector<std::string> names;
  std::set<std::string> used;  // lower case: case-insensitive file systems
  for (const std::string& label : labels) {
    const std::string base = FileNameOf(label);
    std::string name = base;
    for (int k = 2; !used.insert(AsciiLower(name)).second; ++k) name = base + "-" + std::to_string(k);
    names.push_back(name);
  }
  return names;
}

}  // namespace semap
