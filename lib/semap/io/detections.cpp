#include "semap/io/detections.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

namespace semap {
namespace {

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return {};
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.push_back(Trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

double ParseNumber(const std::string& text, const std::string& what, const std::string& path, int line) {
  if (text.empty()) throw InputError(path, line, what + " is empty");
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE) {
    throw InputError(path, line, what + " is not a number: '" + text + "'");
  }
  return value;
}

float ParseScore(const std::string& text, const std::string& what, const std::string& path, int line) {
  const double score = ParseNumber(text, what, path, line);
  if (!std::isfinite(score)) throw InputError(path, line, what + " is not finite");
  if (score < 0.0) throw InputError(path, line, what + " is negative");
  return static_cast<float>(score);
}

}  // namespace

std::vector<DetectionRow> ReadDetections(const std::string& path, const Intrinsics& intrinsics) {
  std::ifstream in = OpenText(path, "detections file");
  std::string text;
  int line_no = 0;
  bool header_seen = false;
  std::vector<DetectionRow> rows;
  while (std::getline(in, text)) {
    ++line_no;
    const std::string trimmed = Trim(text);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const std::vector<std::string> fields = SplitCsv(trimmed);
    if (!header_seen) {
      header_seen = true;
      if (fields.size() < 7 || fields[0] != "timestamp" || fields[1] != "label" || fields[2] != "score") {
        throw InputError(path, line_no,
                         "expected header 'timestamp,label,score,x_min,y_min,x_max,y_max[,label2,score2,...]'");
      }
      continue;
    }
    if (fields.size() < 7) {
      throw InputError(path, line_no, "expected 7 columns, found " + std::to_string(fields.size()));
    }
    if ((fields.size() - 7) % 2 != 0) {
      throw InputError(path, line_no, "top-k alternatives must come in label,score pairs");
    }
    DetectionRow row;
    row.line = line_no;
    row.timestamp = ParseNumber(fields[0], "timestamp", path, line_no);
    if (!std::isfinite(row.timestamp)) throw InputError(path, line_no, "timestamp is not finite");
    BoxDetection& d = row.detection;
    d.label = fields[1];
    if (d.label.empty()) throw InputError(path, line_no, "label is empty");
    d.score = ParseScore(fields[2], "score", path, line_no);
    const char* names[4] = {"x_min", "y_min", "x_max", "y_max"};
    double box[4];
    for (int i = 0; i < 4; ++i) {
      box[i] = ParseNumber(fields[3 + i], names[i], path, line_no);
      if (!std::isfinite(box[i])) throw InputError(path, line_no, std::string(names[i]) + " is not finite");
    }
    if (box[0] >= box[2]) throw InputError(path, line_no, "x_min >= x_max");
    if (box[1] >= box[3]) throw InputError(path, line_no, "y_min >= y_max");
    if (box[0] < 0.0 || box[1] < 0.0 || box[2] > intrinsics.width || box[3] > intrinsics.height) {
      throw InputError(path, line_no,
                       "box outside the " + std::to_string(intrinsics.width) + "x" +
                           std::to_string(intrinsics.height) + " image");
    }
    d.x_min = static_cast<float>(box[0]);
    d.y_min = static_cast<float>(box[1]);
    d.x_max = static_cast<float>(box[2]);
    d.y_max = static_cast<float>(box[3]);
    for (size_t i = 7; i + 1 < fields.size(); i += 2) {
      const int k = static_cast<int>((i - 7) / 2) + 2;
      if (fields[i].empty() && fields[i + 1].empty()) continue;  // padding of shorter top-k lists
      ScoredLabel alt;
      alt.label = fields[i];
      if (alt.label.empty()) throw InputError(path, line_no, "label" + std::to_string(k) + " is empty");
      alt.score = ParseScore(fields[i + 1], "score" + std::to_string(k), path, line_no);
      d.alternatives.push_back(alt);
    }
    rows.push_back(std::move(row));
  }
  if (!header_seen) throw InputError(path, "empty detections file (no header)");
  return rows;
}

std::vector<std::vector<BoxDetection>> GroupDetectionsByFrame(const std::vector<DetectionRow>& rows,
                                                           const std::vector<double>& frame_timestamps,
                                                           double max_dt_s, int* unmatched) {
  std::vector<std::vector<BoxDetection>> frames(frame_timestamps.size());
  int missed = 0;
  for (const DetectionRow& row : rows) {
    const auto it = std::lower_bound(frame_timestamps.begin(), frame_timestamps.end(), row.timestamp);
    int best = -1;
    double best_dt = 0.0;
    for (auto c : {it - (it != frame_timestamps.begin() ? 1 : 0), it}) {
      if (c == frame_timestamps.end()) continue;
      const double dt = std::abs(*c - row.timestamp);
      if (dt <= max_dt_s && (best < 0 || dt < best_dt)) {
        best = static_cast<int>(c - frame_timestamps.begin());
        best_dt = dt;
      }
    }
    if (best < 0) {
      ++missed;
      continue;
    }
    frames[best].push_back(row.detection);
  }
  if (unmatched) *unmatched = missed;
  return frames;
}

}  // namespace semap
