// semap detect: an object detector (OpenCV dnn: YOLO or SSD) over a
// sequence's color frames -> detections.csv, the boxes semap map reads.
#include <opencv2/core.hpp>
#include <filesystem>
#include <iostream>
#include <map>

#include "cli.hpp"
#include "network_options.hpp"
#include "semap/base/error.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/network/sequence_inference.hpp"

namespace semap::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kExamples =
    "  semap detect SEQ --preset yolo-fastest-1.1-xl --model yolo-fastest-1.1-xl.weights \\\n"
    "      --config yolo-fastest-1.1-xl.cfg\n"
    "  semap detect SEQ --preset yolov4-tiny --model yolov4-tiny.weights --config yolov4-tiny.cfg \\\n"
    "      --classes coco.names --conf 0.4 --nms-per-class --out boxes.csv\n"
    "  semap detect SEQ --preset mobilenet-ssd --model MobileNetSSD_deploy.caffemodel \\\n"
    "      --config MobileNetSSD_deploy.prototxt\n";

/// "cup 12, chair 9, ...": boxes per label, most first.
std::string CountsByLabel(const std::vector<DetectionRow>& rows) {
  std::map<std::string, int> counts;
  for (const DetectionRow& row : rows) ++counts[row.detection.label];
  std::vector<std::pair<int, std::string>> sorted;
  for (const auto& [label, count] : counts) sorted.emplace_back(-count, label);
  std::sort(sorted.begin(), sorted.end());
  std::string text;
  for (size_t i = 0; i < sorted.size() && i < 8; ++i) {
    text += (i ? ", " : "") + sorted[i].second + " " + std::to_string(-sorted[i].first);
  }
  return text.empty() ? "none" : text;
}

}  // namespace

int RunDetect(int argc, char** argv) {
  DetectorConfig config;
  NetworkRun run;
  po::options_description options("semap detect options");
  po::positional_options_description positional;
  AddNetworkRunOptions(options, positional, run, "detections.csv");
  AddDetectorOptions(options, config, "", argc, argv);
  po::variables_map vm;
  Command command{"detect", "semap detect SEQ_DIR --model FILE [--config FILE] --classes FILE [options]",
                  kExamples};
  command.settings_flag = "settings";
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;
  Validate(config);
  const Sequence sequence = StartNetworkRun(run, "detect", "detections.csv", config.files, config.classes);
  Detector detector(config);
  const bool quiet = vm["quiet"].as<bool>();
  Progress progress("frames", static_cast<int>(sequence.frames.size()), quiet);
  const DetectedSequence result = DetectSequence(sequence, detector, [&](int done, int) { progress.Update(done); });
  progress.Finish();
  std::ostringstream csv;
  WriteDetectionsCsv(csv, result.rows);
  ThrowIfInterrupted();
  WriteOwnedFile(run.out_path, "detect", csv.str());

  const double frames = static_cast<double>(sequence.frames.size());
  std::printf("semap detect (%s output): %zu frames, %.1f frames/s (network %.1f ms/frame), %zu boxes\n",
              ToString(detector.output()), sequence.frames.size(), 1000.0 * frames / result.time.total_ms,
              result.time.network_ms / frames, result.rows.size());
  std::printf("  boxes per label: %s\n", CountsByLabel(result.rows).c_str());
  std::printf("wrote %s\n", run.out_path.c_str());
  return kOk;
}

}  // namespace semap::cli
