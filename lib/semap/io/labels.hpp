// Per-frame classifier probabilities (labels.csv) and the label preselection
// of Escalona et al. Sec. III-B: keep the most frequent labels over the
// sequence, apply hand-made keep/drop lists, renormalize per frame.
#pragma once

#include <Eigen/Core>
#include <iosfwd>
#include <string>
#include <vector>

namespace semap {

/// labels.csv: header "timestamp,<label 1>,...", one row per color frame.
struct LabelTable {
  std::vector<std::string> names;  ///< label names, in column order
  std::vector<double> timestamps;  ///< row times [s]
  std::vector<int> lines;          ///< 1-based file line of each row
  Eigen::MatrixXf probabilities;   ///< rows x labels, each in [0, 1]
};

/// Throws InputError (file:line) on a malformed header (no timestamp column,
/// duplicate or empty label), a row with the wrong number of fields, a value
/// that is not a number, NaN, negative or above 1, a repeated timestamp, or
/// a file without rows.
LabelTable ReadLabelsCsv(const std::string& path);

/// Writes `table` as labels.csv (timestamps with 6 decimals, probabilities
/// with 6 significant digits); ReadLabelsCsv reads it back.
void WriteLabelsCsv(std::ostream& out, const LabelTable& table);

/// Reorders `table` to one row per frame time: the row nearest in time
/// within max_dt. Throws InputError naming `path` when a frame has no row, or
/// when a row matches none of `known_times` (times of all color images).
LabelTable MatchLabelsToFrames(const LabelTable& table, const std::string& path,
                               const std::vector<double>& frame_times,
                               const std::vector<double>& known_times, double max_dt_s);

struct PreselectConfig {
  int top_n = 15;                  ///< labels with the largest summed probability kept
  std::vector<std::string> keep;   ///< labels always kept (added to the top N)
  std::vector<std::string> drop;   ///< labels removed by hand (paper Sec. III-B)
  std::string keep_file;           ///< more labels to keep: one per line, '#' comments ("" = none)
  std::string drop_file;           ///< more labels to drop, the same way (drops win over keeps)
};

/// Throws UsageError naming the flag (top_n < 1).
void Validate(const PreselectConfig& config);

struct LabelSummary {
  std::string name;
  double summed_probability = 0.0;  ///< sum over frames of the raw probability
  bool selected = false;
};

struct Preselection {
  std::vector<LabelSummary> ranking;  ///< all labels, largest sum first (Table I)
  std::vector<int> selected;          ///< columns of the kept labels, in ranking order
  std::vector<std::string> names;     ///< names of the kept labels
  Eigen::MatrixXf normalized;         ///< rows x kept labels; each row sums to 1 (or is 0)
};

/// Throws UsageError("--keep"/"--drop") for a name that is not a label, and
/// InputError(file, line) for a line of keep_file/drop_file that is not one.
Preselection Preselect(const LabelTable& table, const PreselectConfig& config);

/// A safe, readable file name (without extension) for a label: ASCII
/// letters, digits, '-', '_', '.' and non-ASCII UTF-8 characters are kept,
/// every other byte becomes '_' ("file cabinet" -> "file_cabinet", "a/b" ->
/// "a_b", "кот" -> "кот"); a leading '.' becomes '_'; "" -> "label"; at most
/// 100 bytes. Different labels can give the same name: see LabelFileNames.
std::string FileNameOf(const std::string& label);

/// One file name per label, all different (compared case-insensitively):
/// the first label to claim FileNameOf(label) keeps it, later ones get "-2",
/// "-3", ... ("a/b", "a b" -> "a_b", "a_b-2"). Stable for a given label order.
std::vector<std::string> LabelFileNames(const std::vector<std::string>& labels);

}  // namespace semap
