// The network outputs of a sequence, matched to its frames: a classifier's
// label probabilities (labels.csv), preselected and renormalized as in
// Escalona et al. Sec. III-B, or a detector's boxes (detections.csv).
// FrameLabels is one frame's share, handed to the labeling method.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "semap/io/detections.hpp"
#include "semap/io/labels.hpp"
#include "semap/io/sequence.hpp"

namespace semap {

/// Which network output a labeling method reads.
enum class LabelSource {
  kClassifier,  ///< per-frame probabilities over labels (labels.csv)
  kDetector,    ///< per-frame boxes with a label and score (detections.csv)
};

/// A detector run inline: the boxes of a frame's 8-bit BGR color image.
using DetectFunction = std::function<std::vector<BoxDetection>(const cv::Mat& color)>;

/// The network outputs of a run: files, or a detector run on each frame.
struct MapInputs {
  std::string labels_path;      ///< classifier: labels.csv
  std::string detections_path;  ///< detector: detections.csv (unless `detect` is set)
  DetectFunction detect;        ///< detector inline (semap map --detector); empty: read detections.csv
};

/// One frame's network output: the renormalized probabilities of the selected
/// labels (classifier) or the frame's boxes (detector); the other is empty.
struct FrameLabels {
  Eigen::VectorXf probabilities;
  const std::vector<BoxDetection>* boxes = nullptr;
};

struct SequenceLabels {
  LabelSource source = LabelSource::kClassifier;
  // Classifier.
  std::vector<LabelSummary> ranking;   ///< every label, largest summed probability first (Table I)
  std::vector<std::string> selected;   ///< the kept labels
  Eigen::MatrixXf probabilities;       ///< frames x selected labels, renormalized per frame
  // Detector.
  std::vector<std::vector<BoxDetection>> boxes;  ///< per frame
  int unmatched_rows = 0;              ///< detection rows matching no frame

  /// The share of frame `frame` (index into the sequence's frames).
  FrameLabels Of(size_t frame) const;
};

/// Throws InputError naming the file when the method's input is missing
/// (an inline detector needs no file).
void RequireLabelInput(LabelSource source, const MapInputs& inputs);

/// Reads and matches the input `source` names to the frames of `sequence`
/// (within max_dt_s); classifier labels are preselected by `preselect`. With
/// an inline detector, every frame starts without boxes (the pipeline fills them).
SequenceLabels ReadSequenceLabels(LabelSource source, const MapInputs& inputs, const Sequence& sequence,
                                  const PreselectConfig& preselect, double max_dt_s);

}  // namespace semap
