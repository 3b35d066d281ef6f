// A network over a recorded sequence: every frame's color image decoded on
// its own thread, ahead of the network, in frame order. The results are the
// tables semap map reads (labels.csv, detections.csv).
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "semap/io/detections.hpp"
#include "semap/io/labels.hpp"
#include "semap/io/sequence.hpp"
#include "semap/network/classifier.hpp"
#include "semap/network/detector.hpp"

namespace semap {

/// The 8-bit BGR color image of a frame; throws InputError naming the file.
cv::Mat LoadColor(const FrameEntry& frame);

/// Where the time of a network run went [ms].
struct InferenceTimes {
  double wait_ms = 0;     ///< the network waiting for decoded images
  double network_ms = 0;  ///< blobs, forward passes and decoding of outputs
  double total_ms = 0;    ///< the whole run
};

struct ClassifiedSequence {
  LabelTable table;              ///< one row per frame, probabilities per class
  bool softmax_applied = false;  ///< whether softmax was applied (mode auto: decided over all frames)
  InferenceTimes time;
};

/// Classifies the color image of each frame of `sequence`, `batch` images
/// per forward pass; `progress` (may be empty) gets (done, total) per frame.
ClassifiedSequence ClassifySequence(const Sequence& sequence, Classifier& classifier,
                                    const std::function<void(int, int)>& progress = {});

struct DetectedSequence {
  std::vector<DetectionRow> rows;  ///< the boxes of every frame, in frame order
  InferenceTimes time;
};

DetectedSequence DetectSequence(const Sequence& sequence, Detector& detector,
                                const std::function<void(int, int)>& progress = {});

}  // namespace semap
