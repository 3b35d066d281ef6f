#include "semap/network/sequence_inference.hpp"

#include <chrono>
#include <optional>

#include "semap/base/async_stage.hpp"
#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/io/image_file.hpp"

namespace semap {

namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

cv::Mat LoadColor(const FrameEntry& frame) {
  return ReadImage(frame.color_path, ImageRead::kColor, "color image");
}

ClassifiedSequence ClassifySequence(const Sequence& sequence, Classifier& classifier,
                                    const std::function<void(int, int)>& progress) {
  const auto start = Clock::now();
  const int total = static_cast<int>(sequence.frames.size());
  const int batch = classifier.config().batch;
  AsyncStage<cv::Mat> decode(
      [&, n = 0]() mutable -> std::optional<cv::Mat> {
        if (n == total) return std::nullopt;
        return LoadColor(sequence.frames[n++]);
      },
      2 * batch + 2);

  ClassifiedSequence result;
  LabelTable& table = result.table;
  table.names = classifier.names();
  table.probabilities.resize(total, static_cast<Eigen::Index>(table.names.size()));
  for (int first = 0; first < total; first += batch) {
    const auto wait_start = Clock::now();
    std::vector<cv::Mat> images;
    for (int i = first; i < std::min(total, first + batch); ++i) {
      std::optional<cv::Mat> image = decode.Next();
      if (!image) throw Error("internal: decoding stopped early");
      images.push_back(std::move(*image));
    }
    result.time.wait_ms += MsSince(wait_start);
    const auto network_start = Clock::now();
    table.probabilities.middleRows(first, static_cast<Eigen::Index>(images.size())) = classifier.Scores(images);
    result.time.network_ms += MsSince(network_start);
    for (size_t i = 0; i < images.size(); ++i) {
      const size_t frame = static_cast<size_t>(first) + i;
      table.timestamps.push_back(sequence.frames[frame].timestamp);
      table.lines.push_back(static_cast<int>(frame) + 2);
      if (progress) progress(static_cast<int>(frame) + 1, total);
    }
  }
  // One softmax decision for the whole run, so that every frame is treated alike.
  result.softmax_applied = ToProbabilities(table.probabilities, classifier.config().softmax);
  result.time.total_ms = MsSince(start);
  return result;
}

DetectedSequence DetectSequence(const Sequence& sequence, Detector& detector,
                                const std::function<void(int, int)>& progress) {
  const auto start = Clock::now();
  const int total = static_cast<int>(sequence.frames.size());
  AsyncStage<cv::Mat> decode([&, n = 0]() mutable -> std::optional<cv::Mat> {
    if (n == total) return std::nullopt;
    return LoadColor(sequence.frames[n++]);
  });
  DetectedSequence result;
  for (int n = 0; n < total; ++n) {
    const auto wait_start = Clock::now();
    std::optional<cv::Mat> image = decode.Next();
    if (!image) throw Error("internal: decoding stopped early");
    result.time.wait_ms += MsSince(wait_start);
    const auto network_start = Clock::now();
    const std::vector<BoxDetection> boxes = detector.Detect(*image);
    result.time.network_ms += MsSince(network_start);
    const FrameEntry& frame = sequence.frames[static_cast<size_t>(n)];
    for (const BoxDetection& box : boxes) result.rows.push_back({frame.timestamp, 0, box});
    if (progress) progress(n + 1, total);
  }
  result.time.total_ms = MsSince(start);
  return result;
}

}  // namespace semap
