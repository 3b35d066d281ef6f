#include "semap/mapping/frame_labels.hpp"

#include <filesystem>

#include "semap/base/error.hpp"

namespace semap {

FrameLabels SequenceLabels::Of(size_t frame) const {
  FrameLabels labels;
  if (source == LabelSource::kClassifier) {
    labels.probabilities = probabilities.row(static_cast<Eigen::Index>(frame)).transpose();
  } else {
    labels.boxes = &boxes[frame];
  }
  return labels;
}

void RequireLabelInput(LabelSource source, const MapInputs& inputs) {
  if (source == LabelSource::kClassifier && !std::filesystem::exists(inputs.labels_path)) {
    throw InputError(inputs.labels_path, "missing (labels.csv, or give --labels FILE)");
  }
  if (source == LabelSource::kDetector && !inputs.detect && !std::filesystem::exists(inputs.detections_path)) {
    throw InputError(inputs.detections_path, "missing (detections.csv, or give --detections FILE)");
  }
}

SequenceLabels ReadSequenceLabels(LabelSource source, const MapInputs& inputs, const Sequence& sequence,
                                  const PreselectConfig& preselect, double max_dt_s) {
  RequireLabelInput(source, inputs);
  std::vector<double> frame_times;
  for (const auto& f : sequence.frames) frame_times.push_back(f.timestamp);
  SequenceLabels labels;
  labels.source = source;
  if (source == LabelSource::kClassifier) {
    const LabelTable table = MatchLabelsToFrames(ReadLabelsCsv(inputs.labels_path), inputs.labels_path,
                                                 frame_times, sequence.color_timestamps, max_dt_s);
    Preselection selection = Preselect(table, preselect);
    labels.ranking = std::move(selection.ranking);
    labels.selected = std::move(selection.names);
    labels.probabilities = std::move(selection.normalized);
  } else if (inputs.detect) {
    labels.boxes.resize(sequence.frames.size());
  } else {
    labels.boxes = GroupDetectionsByFrame(ReadDetections(inputs.detections_path, sequence.intrinsics),
                                          frame_times, max_dt_s, &labels.unmatched_rows);
  }
  return labels;
}

}  // namespace semap
