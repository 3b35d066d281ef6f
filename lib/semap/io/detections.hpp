// Object-detector output of a sequence: detections.csv with a header and rows
// "timestamp,label,score,x_min,y_min,x_max,y_max[,label2,score2,...]" (boxes in
// pixels, origin at the top-left image corner; extra pairs are the detector's
// top-k alternatives). Rows are grouped per frame by nearest timestamp.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "semap/io/camera.hpp"

namespace semap {

/// A label with its detector score.
struct ScoredLabel {
  std::string label;
  float score = 0.0f;  ///< detector confidence, >= 0 (need not be <= 1)
};

/// One detector box (read from detections.csv or made by semap synth).
struct BoxDetection {
  std::string label;
  float score = 0.0f;                    ///< >= 0
  float x_min = 0, y_min = 0;            ///< [px], 0 <= x_min < x_max <= width
  float x_max = 0, y_max = 0;            ///< [px], 0 <= y_min < y_max <= height
  std::vector<ScoredLabel> alternatives; ///< top-k alternatives, as in the file
};

/// One row of detections.csv.
struct DetectionRow {
  double timestamp = 0.0;  ///< [s]
  int line = 0;            ///< 1-based line in the file
  BoxDetection detection;
};

/// Reads detections.csv. Throws InputError with file and line on a missing
/// file, a bad header, missing columns, a non-number, a NaN or negative score,
/// x_min >= x_max or y_min >= y_max, or a box outside [0, width] x [0, height]
/// of `intrinsics`. An empty file (header only) gives no rows.
std::vector<DetectionRow> ReadDetections(const std::string& path, const Intrinsics& intrinsics);

/// Writes `rows` as detections.csv (header, then one row per box with its
/// alternatives; pixels with 1 decimal, scores with 4); ReadDetections
/// reads it back.
void WriteDetectionsCsv(std::ostream& out, const std::vector<DetectionRow>& rows);

/// `box` as WriteDetectionsCsv writes it and ReadDetections reads it back
/// (pixels to 0.1, scores to 1e-4): a run that uses its boxes directly then
/// gives the same result as a run from its detections.csv.
BoxDetection RoundedAsInCsv(const BoxDetection& box);

/// Detections of each frame: result[i] holds the rows whose timestamp is
/// nearest to frame_timestamps[i] (sorted ascending) within `max_dt_s`.
/// Rows matching no frame are counted in `unmatched` (when given).
std::vector<std::vector<BoxDetection>> GroupDetectionsByFrame(const std::vector<DetectionRow>& rows,
                                                           const std::vector<double>& frame_timestamps,
                                                           double max_dt_s = 0.02,
                                                           int* unmatched = nullptr);

}  // namespace semap
