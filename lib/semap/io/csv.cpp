#include "semap/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <system_error>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

namespace semap {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

std::string TrimBlanks(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && IsBlank(s[a])) ++a;
  while (b > a && IsBlank(s[b - 1])) --b;
  return s.substr(a, b - a);
}

}  // namespace

CsvReader::CsvReader(std::istream& in, std::string path, CsvOptions options)
    : in_(in), path_(std::move(path)), options_(options) {}

bool CsvReader::ReadLine(std::string& line) {
  if (!std::getline(in_, line)) return false;
  ++line_;
  if (line_ == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

bool CsvReader::Next(CsvRecord& record) {
  std::string line;
  while (true) {
    if (!ReadLine(line)) return false;
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    if (options_.comments && line[first] == '#') continue;
    break;
  }
  record.fields.clear();
  record.line = line_;
  enum class State { kStart, kUnquoted, kQuoted, kAfterQuote } state = State::kStart;
  std::string field;
  for (size_t i = 0;; ++i) {
    if (i == line.size()) {
      if (state != State::kQuoted) break;
      // A line break inside quotes belongs to the field.
      if (!ReadLine(line)) throw InputError(path_, record.line, "a quoted field never closes");
      field += '\n';
      i = static_cast<size_t>(-1);
      continue;
    }
    const char c = line[i];
    switch (state) {
      case State::kStart:
        if (IsBlank(c)) break;
        if (c == '"') {
          state = State::kQuoted;
        } else if (c == ',') {
          record.fields.emplace_back();
        } else {
          field += c;
          state = State::kUnquoted;
        }
        break;
      case State::kUnquoted:
        if (c == ',') {
          record.fields.push_back(TrimBlanks(field));
          field.clear();
          state = State::kStart;
        } else {
          field += c;
        }
        break;
      case State::kQuoted:
        if (c != '"') {
          field += c;
        } else if (i + 1 < line.size() && line[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          state = State::kAfterQuote;
        }
        break;
      case State::kAfterQuote:
        if (c == ',') {
          record.fields.push_back(std::move(field));
          field.clear();
          state = State::kStart;
        } else if (!IsBlank(c)) {
          throw InputError(path_, record.line,
                           "text after the closing quote of field " + std::to_string(record.fields.size() + 1));
        }
        break;
    }
  }
  record.fields.push_back(state == State::kUnquoted ? TrimBlanks(field) : std::move(field));
  return true;
}

std::vector<CsvRecord> ParseCsv(const std::string& text, const std::string& path, CsvOptions options) {
  std::istringstream in(text);
  CsvReader reader(in, path, options);
  std::vector<CsvRecord> records;
  CsvRecord record;
  while (reader.Next(record)) records.push_back(record);
  return records;
}

NumberStatus ParseNumber(std::string_view text, double* value) {
  if (text.empty()) return NumberStatus::kEmpty;
  // from_chars takes no '+' and is locale-independent; it reads "nan"/"inf" too.
  if (text[0] == '+' && text.size() > 1 && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v, std::chars_format::general);
  if (ec == std::errc::result_out_of_range && end == text.data() + text.size()) return NumberStatus::kOutOfRange;
  if (ec != std::errc() || end != text.data() + text.size()) return NumberStatus::kNotANumber;
  *value = v;
  return std::isfinite(v) ? NumberStatus::kOk : NumberStatus::kNotFinite;
}

double CsvNumber(const std::string& path, const CsvRecord& record, size_t column, const std::string& what) {
  const std::string empty;
  const std::string& text = column < record.fields.size() ? record.fields[column] : empty;
  double value = 0.0;
  const NumberStatus status = ParseNumber(text, &value);
  if (status == NumberStatus::kOk) return value;
  if (status == NumberStatus::kEmpty) throw InputError(path, record.line, what + " is empty");
  const char* problem = status == NumberStatus::kNotFinite   ? " is not finite: '"
                        : status == NumberStatus::kOutOfRange ? " is out of range: '"
                                                              : " is not a number: '";
  throw InputError(path, record.line,
                   what + problem + Excerpt(text) + "' (column " + std::to_string(column + 1) + ")");
}

std::string CsvField(const std::string& field) {
  const bool plain = field.find_first_of(",\"\r\n") == std::string::npos &&
                     (field.empty() || (!IsBlank(field.front()) && !IsBlank(field.back()) && field[0] != '#'));
  if (plain) return field;
  std::string quoted = "\"";
  for (char c : field) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

}  // namespace semap
