// CSV as semap reads and writes it (labels.csv, detections.csv, posts.csv and
// the map outputs): RFC 4180 records (quoted fields with "" for a quote, and
// commas or line breaks inside quotes), LF or CRLF line ends, an optional
// UTF-8 byte-order mark, blank lines skipped. Unquoted fields are trimmed of
// spaces and tabs. Numbers are parsed strictly: the whole field, finite,
// C locale; errors name file:line and the column.
#pragma once

#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace semap {

/// One record: its fields (unquoted, unescaped) and the 1-based line where it starts.
struct CsvRecord {
  std::vector<std::string> fields;
  int line = 0;
};

struct CsvOptions {
  bool comments = true;  ///< skip lines whose first non-blank character is '#'
};

/// Reads records one at a time from a stream (OpenText's, or any istream).
class CsvReader {
 public:
  /// `path` names the input in messages.
  CsvReader(std::istream& in, std::string path, CsvOptions options = {});

  /// The next record into `record`; false at the end of the input. Throws
  /// InputError(path, line) on a quoted field that never closes or text after
  /// a closing quote.
  bool Next(CsvRecord& record);
  const std::string& path() const { return path_; }

 private:
  bool ReadLine(std::string& line);

  std::istream& in_;
  std::string path_;
  CsvOptions options_;
  int line_ = 0;
};

/// All records of `text` (for tests and small inputs).
std::vector<CsvRecord> ParseCsv(const std::string& text, const std::string& path = "<text>",
                                CsvOptions options = {});

enum class NumberStatus {
  kOk,
  kEmpty,
  kNotANumber,  ///< not a decimal number over the whole text
  kNotFinite,   ///< "nan", "inf" (value holds it)
  kOutOfRange,  ///< beyond the range of double ("1e999", "1e-999")
};

/// Parses the whole of `text` as a decimal number (C locale, optional sign,
/// exponent allowed, no spaces, no hex). `value` is set for kOk and kNotFinite.
NumberStatus ParseNumber(std::string_view text, double* value);

/// Field `column` (0-based) of `record` as a finite number. Throws
/// InputError(path, record.line) "<what> is empty", "<what> is not a number:
/// '<text>' (column N)", "<what> is not finite: ..." or "<what> is out of range: ...".
/// A missing column is "<what> is empty".
double CsvNumber(const std::string& path, const CsvRecord& record, size_t column, const std::string& what);

/// `field` as one CSV field: unchanged unless it holds a comma, a quote, a
/// line break, leading or trailing blanks or a leading '#'; then quoted, with
/// each quote doubled (RFC 4180). CsvReader reads it back unchanged.
std::string CsvField(const std::string& field);

}  // namespace semap
