#include "semap/io/detections.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/io/csv.hpp"

namespace semap {
namespace {

float Score(const std::string& path, const CsvRecord& record, size_t column, const std::string& what) {
  double score = 0.0;
  if (ParseNumber(record.fields[column], &score) == NumberStatus::kNotFinite) {
    throw InputError(path, record.line, what + " is not finite");
  }
  score = CsvNumber(path, record, column, what);
  if (score < 0.0) throw InputError(path, record.line, what + " is negative");
  return static_cast<float>(score);
}

}  // namespace

namespace {

/// `value` rounded to `decimals` as printf rounds it (ties to even).
float RoundTo(float value, double scale) {
  return static_cast<float>(std::nearbyint(static_cast<double>(value) * scale) / scale);
}

}  // namespace

BoxDetection RoundedAsInCsv(const BoxDetection& box) {
  BoxDetection r = box;
  r.score = RoundTo(box.score, 1e4);
  r.x_min = RoundTo(box.x_min, 10), r.y_min = RoundTo(box.y_min, 10);
  r.x_max = RoundTo(box.x_max, 10), r.y_max = RoundTo(box.y_max, 10);
  for (ScoredLabel& alternative : r.alternatives) alternative.score = RoundTo(alternative.score, 1e4);
  return r;
}

void WriteDetectionsCsv(std::ostream& out, const std::vector<DetectionRow>& rows) {
  out << "timestamp,label,score,x_min,y_min,x_max,y_max\n";
  char text[160];
  for (const DetectionRow& row : rows) {
    const BoxDetection& d = row.detection;
    std::snprintf(text, sizeof text, "%.6f,", row.timestamp);
    out << text << CsvField(d.label);
    std::snprintf(text, sizeof text, ",%.4f,%.1f,%.1f,%.1f,%.1f", d.score, d.x_min, d.y_min, d.x_max, d.y_max);
    out << text;
    for (const ScoredLabel& alternative : d.alternatives) {
      std::snprintf(text, sizeof text, ",%.4f", alternative.score);
      out << ',' << CsvField(alternative.label) << text;
    }
    out << '\n';
  }
}

std::vector<DetectionRow> ReadDetections(const std::string& path, const Intrinsics& intrinsics) {
  std::ifstream in = OpenText(path, "detections file");
  CsvReader reader(in, path);
  CsvRecord record;
  bool header_seen = false;
  std::vector<DetectionRow> rows;
  while (reader.Next(record)) {
    const std::vector<std::string>& fields = record.fields;
    const int line_no = record.line;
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
    double timestamp = 0.0;
    if (ParseNumber(fields[0], &timestamp) == NumberStatus::kNotFinite) {
      throw InputError(path, line_no, "timestamp is not finite");
    }
    row.timestamp = CsvNumber(path, record, 0, "timestamp");
    BoxDetection& d = row.detection;
    d.label = fields[1];
    if (d.label.empty()) throw InputError(path, line_no, "label is empty");
    for (size_t i = 1; i < fields.size(); i += (i == 1 ? 6 : 2)) {
      if (fields[i].find_first_of("\r\n") != std::string::npos) {
        throw InputError(path, line_no, "a label holds a line break (column " + std::to_string(i + 1) + ")");
      }
    }
    d.score = Score(path, record, 2, "score");
    const char* names[4] = {"x_min", "y_min", "x_max", "y_max"};
    double box[4];
    for (int i = 0; i < 4; ++i) {
      if (ParseNumber(fields[3 + i], &box[i]) == NumberStatus::kNotFinite) {
        throw InputError(path, line_no, std::string(names[i]) + " is not finite");
      }
      box[i] = CsvNumber(path, record, 3 + i, names[i]);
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
      alt.score = Score(path, record, i + 1, "score" + std::to_string(k));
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
