// An object detector run with OpenCV dnn, and the decoding of its outputs
// into boxes: YOLO rows [cx, cy, w, h, objectness, class scores...]
// (normalised to the input; the class scores as OpenCV's region layer gives
// them, already times objectness) or SSD DetectionOutput rows [image, class,
// score, x_min, y_min, x_max, y_max] (normalised). Then a score threshold,
// non-maximum suppression (cv::dnn::NMSBoxes) and clipping to the image.
#pragma once

#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

#include "semap/base/settings.hpp"
#include "semap/io/detections.hpp"
#include "semap/network/network.hpp"
#include "semap/network/preprocess.hpp"

namespace semap {

enum class DetectorOutput { kAuto, kYolo, kSsd };
DetectorOutput ParseDetectorOutput(const std::string& name);  ///< "auto"|"yolo"|"ssd"
const char* ToString(DetectorOutput output);

struct DetectorConfig {
  NetworkFiles files;
  std::string classes;                 ///< classes file, one per line in class-id order
  Preprocess preprocess{320, 320, 1.0 / 255, {0, 0, 0}, true, false};
  DetectorOutput output = DetectorOutput::kAuto;  ///< auto: from the output shape
  int class_offset = 0;                ///< network class id of the first classes line (SSD background: 1)
  double conf = 0.25;                  ///< boxes are kept when their score is above this
  double nms = 0.45;                   ///< NMS: a box overlapping a better one by more IoU is dropped
  bool nms_per_class = false;          ///< NMS within each class only (default: across classes)
  int top_k = 3;                       ///< classes kept per box: the label and top_k - 1 alternatives
};

/// Throws UsageError naming the flag (with `prefix`: "detector-").
void Validate(const DetectorConfig& config, const std::string& prefix = "");

/// Rows of the detector settings (not the files), flags prefixed with `prefix`.
SettingTable Settings(DetectorConfig& config, const std::string& prefix = "");

/// A box before suppression, in image pixels.
struct Candidate {
  cv::Rect2f box;                     ///< x, y, width, height [px]
  int class_index = 0;                ///< line of the classes file (0-based)
  float score = 0.0f;
  std::vector<std::pair<int, float>> ranked;  ///< best classes (index, score), best first, when the model gives them
};

/// Decodes YOLO rows (one per row of `rows`, CV_32F, 5 + classes columns)
/// of an image of `image_size` fed as `preprocess`: keeps rows whose best
/// class score is above conf, with their top_k classes.
std::vector<Candidate> DecodeYoloRows(const cv::Mat& rows, const cv::Size& image_size, const Preprocess& preprocess,
                                      float conf, int top_k);

/// Decodes SSD DetectionOutput rows (N x 7, CV_32F); classes are
/// class id - class_offset (ids below class_offset, the background, and
/// ids beyond class_count are dropped).
std::vector<Candidate> DecodeSsdRows(const cv::Mat& rows, const cv::Size& image_size, int class_offset,
                                     int class_count, float conf);

/// The candidates that survive non-maximum suppression at IoU `nms`
/// (across classes, or within each class), best score first.
std::vector<Candidate> SuppressOverlaps(const std::vector<Candidate>& candidates, float nms, bool per_class);

/// Boxes clipped to the image (those under 1 px wide or high after clipping
/// dropped) with their label names.
std::vector<BoxDetection> ToBoxDetections(const std::vector<Candidate>& candidates, const cv::Size& image_size,
                                          const std::vector<std::string>& names);

class Detector {
 public:
  /// Loads the network and the classes and runs it once on a blank image:
  /// throws InputError naming the model when an output has a shape that is
  /// neither YOLO rows nor SSD rows, or the classes file when its length
  /// does not match the YOLO class columns.
  explicit Detector(const DetectorConfig& config);

  /// The boxes of one 8-bit BGR image, best first.
  std::vector<BoxDetection> Detect(const cv::Mat& image);

  const std::vector<std::string>& names() const { return names_; }
  DetectorOutput output() const { return output_; }

 private:
  std::vector<Candidate> Decode(const std::vector<cv::Mat>& outputs, const cv::Size& image_size) const;

  DetectorConfig config_;
  cv::dnn::Net net_;
  std::vector<std::string> names_;
  DetectorOutput output_ = DetectorOutput::kYolo;
};

}  // namespace semap
