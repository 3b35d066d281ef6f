#include "semap/network/detector.hpp"

#include <algorithm>
#include <map>
#include <numeric>

#include "semap/base/error.hpp"
#include "semap/network/class_names.hpp"

namespace semap {

DetectorOutput ParseDetectorOutput(const std::string& name) {
  if (name == "auto") return DetectorOutput::kAuto;
  if (name == "yolo") return DetectorOutput::kYolo;
  if (name == "ssd") return DetectorOutput::kSsd;
  throw UsageError("--output", "must be auto, yolo or ssd, not '" + name + "'");
}

const char* ToString(DetectorOutput output) {
  switch (output) {
    case DetectorOutput::kYolo: return "yolo";
    case DetectorOutput::kSsd: return "ssd";
    case DetectorOutput::kAuto: break;
  }
  return "auto";
}

void Validate(const DetectorConfig& config, const std::string& prefix) {
  DetectorConfig copy = config;  // the table binds to fields
  CheckSettings(Settings(copy, prefix));
  Validate(config.preprocess, prefix);
}

SettingTable Settings(DetectorConfig& c, const std::string& prefix) {
  SettingTable table = {
      Text(prefix + "classes", &c.classes, "FILE", "class names, one per line in class-id order (or a preset's list)"),
  };
  Append(table, Settings(c.preprocess, prefix));
  Append(table, {
      Choice(prefix + "output", &c.output, ParseDetectorOutput, ToString,
             "output rows: yolo, ssd, or auto (from the output shape)"),
      Integer(prefix + "class-offset", &c.class_offset, "", "network class id of the first classes line", ">= 0"),
      Real(prefix + "conf", &c.conf, "", "boxes are kept when their score is above this", "[0, 1]"),
      Real(prefix + "nms", &c.nms, "", "non-maximum suppression IoU threshold", "[0, 1]"),
      Switch(prefix + "nms-per-class", &c.nms_per_class, "suppress overlaps within each class only"),
      Integer(prefix + "top-k", &c.top_k, "", "classes written per box: the label and K-1 alternatives", "[1, 20]"),
  });
  return table;
}

std::vector<Candidate> DecodeYoloRows(const cv::Mat& rows, const cv::Size& image_size, const Preprocess& preprocess,
                                      float conf, int top_k) {
  std::vector<Candidate> candidates;
  const int classes = rows.cols - 5;
  if (rows.empty() || classes < 1) return candidates;
  std::vector<int> order(static_cast<size_t>(classes));
  for (int r = 0; r < rows.rows; ++r) {
    const float* row = rows.ptr<float>(r);
    const float* scores = row + 5;
    const int best = static_cast<int>(std::max_element(scores, scores + classes) - scores);
    if (!(scores[best] > conf)) continue;
    // Centre and size are fractions of the network input.
    const float cx = row[0] * preprocess.width, cy = row[1] * preprocess.height;
    const float w = row[2] * preprocess.width, h = row[3] * preprocess.height;
    const cv::Point2f top_left = BlobToImage({cx - w / 2, cy - h / 2}, image_size, preprocess);
    const cv::Point2f bottom_right = BlobToImage({cx + w / 2, cy + h / 2}, image_size, preprocess);
    Candidate c;
    c.box = cv::Rect2f(top_left, bottom_right);
    c.class_index = best;
    c.score = scores[best];
    const int k = std::min(top_k, classes);
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + k, order.end(),
                      [&](int a, int b) { return scores[a] > scores[b] || (scores[a] == scores[b] && a < b); });
    for (int i = 0; i < k; ++i) {
      if (scores[order[i]] > 0) c.ranked.emplace_back(order[i], scores[order[i]]);
    }
    candidates.push_back(std::move(c));
  }
  return candidates;
}

std::vector<Candidate> DecodeSsdRows(const cv::Mat& rows, const cv::Size& image_size, int class_offset,
                                     int class_count, float conf) {
  std::vector<Candidate> candidates;
  for (int r = 0; r < rows.rows; ++r) {
    const float* row = rows.ptr<float>(r);
    const int index = static_cast<int>(row[1]) - class_offset;
    if (index < 0 || index >= class_count || !(row[2] > conf)) continue;
    Candidate c;
    const float w = static_cast<float>(image_size.width), h = static_cast<float>(image_size.height);
    c.box = cv::Rect2f(cv::Point2f(row[3] * w, row[4] * h), cv::Point2f(row[5] * w, row[6] * h));
    c.class_index = index;
    c.score = row[2];
    c.ranked = {{index, row[2]}};
    candidates.push_back(std::move(c));
  }
  return candidates;
}

std::vector<Candidate> SuppressOverlaps(const std::vector<Candidate>& candidates, float nms, bool per_class) {
  std::map<int, std::vector<int>> groups;  // class (or -1 for all) -> candidate indices
  for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
    groups[per_class ? candidates[i].class_index : -1].push_back(i);
  }
  std::vector<Candidate> kept;
  for (const auto& [group, members] : groups) {
    std::vector<cv::Rect2d> boxes;
    std::vector<float> scores;
    for (int i : members) {
      boxes.emplace_back(candidates[i].box);
      scores.push_back(candidates[i].score);
    }
    std::vector<int> survivors;
    cv::dnn::NMSBoxes(boxes, scores, 0.0f, nms, survivors);  // every candidate scores > conf >= 0
    for (int s : survivors) kept.push_back(candidates[members[s]]);
  }
  std::stable_sort(kept.begin(), kept.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  return kept;
}

std::vector<BoxDetection> ToBoxDetections(const std::vector<Candidate>& candidates, const cv::Size& image_size,
                                          const std::vector<std::string>& names) {
  std::vector<BoxDetection> boxes;
  const float w = static_cast<float>(image_size.width), h = static_cast<float>(image_size.height);
  for (const Candidate& c : candidates) {
    BoxDetection d;
    d.x_min = std::clamp(c.box.x, 0.0f, w);
    d.y_min = std::clamp(c.box.y, 0.0f, h);
    d.x_max = std::clamp(c.box.x + c.box.width, 0.0f, w);
    d.y_max = std::clamp(c.box.y + c.box.height, 0.0f, h);
    if (!(d.x_max - d.x_min >= 1 && d.y_max - d.y_min >= 1)) continue;  // under a pixel after clipping
    d.label = names.at(static_cast<size_t>(c.class_index));
    d.score = c.score;
    for (size_t i = 1; i < c.ranked.size(); ++i) {
      d.alternatives.push_back({names.at(static_cast<size_t>(c.ranked[i].first)), c.ranked[i].second});
    }
    boxes.push_back(std::move(d));
  }
  return boxes;
}

namespace {

bool IsYoloShape(const cv::Mat& out) { return out.dims == 2 && out.cols >= 6; }
bool IsSsdShape(const cv::Mat& out) { return out.dims == 4 && out.size[0] == 1 && out.size[1] == 1 && out.size[3] == 7; }

}  // namespace

Detector::Detector(const DetectorConfig& config) : config_(config) {
  Validate(config_);
  if (config_.classes.empty()) throw UsageError("--classes", "is required (a classes file, one class per line)");
  const std::vector<std::string> classes = ReadNetworkClasses(config_.classes);
  net_ = LoadNetwork(config_.files);
  const cv::Mat blank(config_.preprocess.height, config_.preprocess.width, CV_8UC3, cv::Scalar(0, 0, 0));
  std::vector<std::string> layer_names;
  std::vector<cv::Mat> outputs;
  try {
    outputs = Forward(net_, MakeBlob({blank}, config_.preprocess), &layer_names);
  } catch (const Error& e) {
    throw InputError(config_.files.model, e.what());
  }
  // The output kind: given, or the one every output's shape fits.
  output_ = config_.output;
  for (size_t i = 0; i < outputs.size(); ++i) {
    const cv::Mat& out = outputs[i];
    const DetectorOutput fits = IsYoloShape(out) ? DetectorOutput::kYolo
                                : IsSsdShape(out) ? DetectorOutput::kSsd
                                                  : DetectorOutput::kAuto;
    if (fits == DetectorOutput::kAuto || (output_ != DetectorOutput::kAuto && fits != output_)) {
      const std::string expected = output_ == DetectorOutput::kYolo  ? "YOLO rows [N, 5 + classes]"
                                   : output_ == DetectorOutput::kSsd ? "SSD DetectionOutput rows [1, 1, N, 7]"
                                                                     : "YOLO rows [N, 5 + classes] nor SSD "
                                                                       "DetectionOutput rows [1, 1, N, 7]";
      throw InputError(config_.files.model, "output layer '" + layer_names.at(i) + "' has shape " + ShapeText(out) +
                                                ", not " + expected);
    }
    output_ = fits;
    if (fits == DetectorOutput::kYolo && static_cast<size_t>(out.cols - 5) != classes.size()) {
      throw InputError(config_.classes, "has " + std::to_string(classes.size()) + " classes but the network " +
                                            config_.files.model + " gives " + std::to_string(out.cols - 5) +
                                            " class scores per box");
    }
  }
  if (outputs.empty()) throw InputError(config_.files.model, "the network has no output layer");
  names_ = ClassNames(classes);
}

std::vector<Candidate> Detector::Decode(const std::vector<cv::Mat>& outputs, const cv::Size& image_size) const {
  std::vector<Candidate> candidates;
  for (const cv::Mat& out : outputs) {
    std::vector<Candidate> part;
    if (output_ == DetectorOutput::kSsd) {
      const cv::Mat rows(out.size[2], 7, CV_32F, const_cast<float*>(out.ptr<float>()));
      part = DecodeSsdRows(rows, image_size, config_.class_offset, static_cast<int>(names_.size()),
                           static_cast<float>(config_.conf));
    } else {
      part = DecodeYoloRows(out, image_size, config_.preprocess, static_cast<float>(config_.conf), config_.top_k);
    }
    candidates.insert(candidates.end(), part.begin(), part.end());
  }
  return candidates;
}

std::vector<BoxDetection> Detector::Detect(const cv::Mat& image) {
  std::vector<cv::Mat> outputs;
  try {
    outputs = Forward(net_, MakeBlob({image}, config_.preprocess));
  } catch (const Error& e) {
    throw InputError(config_.files.model, e.what());
  }
  const std::vector<Candidate> kept =
      SuppressOverlaps(Decode(outputs, image.size()), static_cast<float>(config_.nms), config_.nms_per_class);
  return ToBoxDetections(kept, image.size(), names_);
}

}  // namespace semap
