// Network front-end benchmark: frames/s of SqueezeNet 1.0 (227x227) and
// Yolo-Fastest 1.1-xl (320x320) alone (forward passes on decoded frames, 1
// and 2 OpenCV threads), then whole commands as a user runs them, repeated
// and interleaved, medians: semap classify / detect (the network alone, files
// written), semap map with the network's CSV (the mapping alone), and semap
// map --classifier / --detector (the network inline), with the share of the
// inline run's time spent in the network (summary.json). Last, on every
// recording of --data that has labels.csv / detections.csv (made with the
// same models by OpenCV's Python bindings), how closely semap reproduces them.
//
//   bench_network [--models DIR] [--data DIR] [--sequence NAME] [--reps N]
//                 [--semap PATH] [--work DIR] [--threads N]
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "semap/network/classifier.hpp"
#include "semap/network/detector.hpp"
#include "semap/io/detections.hpp"
#include "semap/io/labels.hpp"
#include "semap/network/sequence_inference.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct Args {
  std::string models = "../shared/models";
  std::string data = "../shared/data";
  std::string sequence = "redkitchen";
  std::string semap = "build/apps/semap";
  std::string work = "/tmp/semap-bench-network";
  int reps = 5;
  int threads = 2;
};

Args Parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--models") a.models = value;
    else if (flag == "--data") a.data = value;
    else if (flag == "--sequence") a.sequence = value;
    else if (flag == "--semap") a.semap = value;
    else if (flag == "--work") a.work = value;
    else if (flag == "--reps") a.reps = std::max(1, std::atoi(value.c_str()));
    else if (flag == "--threads") a.threads = std::max(1, std::atoi(value.c_str()));
    else {
      std::cerr << "bench_network: unknown flag " << flag << "\n";
      std::exit(2);
    }
  }
  return a;
}

/// Wall time of a shell command [ms]; exits when it fails.
double TimeCommand(const std::string& command) {
  const auto start = Clock::now();
  if (std::system((command + " > /dev/null").c_str()) != 0) {
    std::cerr << "bench_network: failed: " << command << "\n";
    std::exit(1);
  }
  return MsSince(start);
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

float Iou(const semap::BoxDetection& a, const semap::BoxDetection& b) {
  const float w = std::min(a.x_max, b.x_max) - std::max(a.x_min, b.x_min);
  const float h = std::min(a.y_max, b.y_max) - std::max(a.y_min, b.y_min);
  if (w <= 0 || h <= 0) return 0;
  const float inter = w * h;
  return inter / ((a.x_max - a.x_min) * (a.y_max - a.y_min) + (b.x_max - b.x_min) * (b.y_max - b.y_min) - inter);
}

/// semap classify / detect against a recording's own labels.csv / detections.csv.
void Reproduce(const std::string& data, const semap::ClassifierConfig& classifier,
               const semap::DetectorConfig& detector) {
  std::printf("\nreproducing each recording's labels.csv and detections.csv (semap classify / detect, same models)\n");
  std::printf("%-16s %-7s %-14s %-12s %-9s %-9s %-16s %-14s\n", "recording", "frames", "max |dp|", "top-1 agree",
              "boxes", "ref boxes", "label recall", "box recall");
  semap::Classifier c(classifier);
  semap::Detector d(detector);
  for (const auto& entry : fs::directory_iterator(data)) {
    const std::string dir = entry.path().string();
    if (!fs::exists(dir + "/labels.csv") || !fs::exists(dir + "/detections.csv")) continue;
    const semap::Sequence sequence = semap::OpenSequence(dir);
    const semap::LabelTable ours = semap::ClassifySequence(sequence, c).table;
    const semap::LabelTable ref = semap::ReadLabelsCsv(dir + "/labels.csv");
    double max_diff = 0;
    int agree = 0, rows = 0;
    for (Eigen::Index r = 0; r < ours.probabilities.rows(); ++r) {
      // The reference row of the same frame time.
      Eigen::Index best = -1;
      for (size_t q = 0; q < ref.timestamps.size(); ++q) {
        if (std::abs(ref.timestamps[q] - ours.timestamps[r]) < 1e-4) best = static_cast<Eigen::Index>(q);
      }
      if (best < 0 || ref.names != ours.names) continue;
      ++rows;
      max_diff = std::max(max_diff, static_cast<double>((ours.probabilities.row(r) - ref.probabilities.row(best))
                                                            .cwiseAbs().maxCoeff()));
      Eigen::Index a = 0, b = 0;
      ours.probabilities.row(r).maxCoeff(&a);
      ref.probabilities.row(best).maxCoeff(&b);
      agree += a == b;
    }
    const std::vector<semap::DetectionRow> boxes = semap::DetectSequence(sequence, d).rows;
    const std::vector<semap::DetectionRow> ref_boxes = semap::ReadDetections(dir + "/detections.csv", sequence.intrinsics);
    std::map<std::string, int> count_ours, count_ref;
    for (const auto& b : boxes) ++count_ours[b.detection.label];
    for (const auto& b : ref_boxes) ++count_ref[b.detection.label];
    int matched_labels = 0;
    for (const auto& [label, n] : count_ref) matched_labels += std::min(n, count_ours[label]);
    int matched_boxes = 0;  // reference boxes with a box of ours, same frame and label, IoU >= 0.5
    for (const auto& r : ref_boxes) {
      for (const auto& o : boxes) {
        if (std::abs(o.timestamp - r.timestamp) < 1e-4 && o.detection.label == r.detection.label &&
            Iou(o.detection, r.detection) >= 0.5f) {
          ++matched_boxes;
          break;
        }
      }
    }
    const double n_ref = std::max<size_t>(1, ref_boxes.size());
    std::printf("%-16s %-7zu %-14.2g %-12.1f %-9zu %-9zu %-16.3f %-14.3f\n", entry.path().filename().c_str(),
                sequence.frames.size(), max_diff, rows ? 100.0 * agree / rows : 0.0, boxes.size(), ref_boxes.size(),
                matched_labels / n_ref, matched_boxes / n_ref);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = Parse(argc, argv);
  const std::string seq = a.data + "/" + a.sequence;
  const std::string squeeze = a.models + "/squeezenet1.0", yolo = a.models + "/yolo-fastest-1.1";
  if (!fs::exists(seq + "/rgb.txt") || !fs::exists(squeeze) || !fs::exists(yolo)) {
    std::cout << "skipped: " << seq << " or the models in " << a.models << " are not available\n";
    return 0;
  }
  std::cout << "command: bench_network --models " << a.models << " --data " << a.data << " --sequence " << a.sequence
            << " --reps " << a.reps << " --threads " << a.threads << " --semap " << a.semap << "\n";

  semap::ClassifierConfig classifier;  // the squeezenet1.0 preset
  classifier.files = {squeeze + "/squeezenet1.0_dc_decoded_fp16.caffemodel", squeeze + "/SqueezeNet_deploy.prototxt"};
  classifier.classes = "imagenet-1k";
  classifier.preprocess = {227, 227, 1.0, {104, 117, 123}, false, false};
  semap::DetectorConfig detector;      // the yolo-fastest-1.1-xl preset
  detector.files = {yolo + "/yolo-fastest-1.1-xl.weights", yolo + "/yolo-fastest-1.1-xl.cfg"};
  detector.classes = yolo + "/coco.names";

  // 1. The networks alone: forward passes on frames decoded beforehand.
  const semap::Sequence sequence = semap::OpenSequence(seq);
  std::vector<cv::Mat> images;
  for (size_t i = 0; i < sequence.frames.size() && i < 100; ++i) images.push_back(semap::LoadColor(sequence.frames[i]));
  std::printf("\nnetwork alone: forward passes on %zu decoded %dx%d frames, median of %d runs\n", images.size(),
              images[0].cols, images[0].rows, a.reps);
  std::printf("%-26s %-8s %-10s %-10s\n", "network", "threads", "ms/frame", "frames/s");
  for (int threads : {1, 2}) {
    cv::setNumThreads(threads);
    semap::Classifier c(classifier);
    semap::Detector d(detector);
    std::vector<double> c_ms, d_ms;
    for (int r = 0; r < a.reps; ++r) {
      auto start = Clock::now();
      for (const cv::Mat& image : images) c.Scores({image});
      c_ms.push_back(MsSince(start) / images.size());
      start = Clock::now();
      for (const cv::Mat& image : images) d.Detect(image);
      d_ms.push_back(MsSince(start) / images.size());
    }
    std::printf("%-26s %-8d %-10.2f %-10.1f\n", "SqueezeNet 1.0 227x227", threads, Median(c_ms), 1000 / Median(c_ms));
    std::printf("%-26s %-8d %-10.2f %-10.1f\n", "Yolo-Fastest-1.1-xl 320x320", threads, Median(d_ms),
                1000 / Median(d_ms));
  }

  // 2. Whole commands, interleaved, outputs written.
  fs::remove_all(a.work);
  fs::create_directories(a.work);
  const std::string w = a.work, s = a.semap, t = " -q --threads " + std::to_string(a.threads);
  const std::string cls_flags = " --preset squeezenet1.0 --model " + classifier.files.model + " --config " +
                                classifier.files.config;
  const std::string det_flags = " --preset yolo-fastest-1.1-xl --model " + detector.files.model + " --config " +
                                detector.files.config + " --classes " + detector.classes;
  const std::string inline_cls = " --classifier " + classifier.files.model + " --classifier-config " +
                                 classifier.files.config + " --classifier-preset squeezenet1.0";
  const std::string inline_det = " --detector " + detector.files.model + " --detector-config " +
                                 detector.files.config + " --detector-preset yolo-fastest-1.1-xl --detector-classes " +
                                 detector.classes;
  struct Run {
    std::string name, command;
    std::vector<double> ms;
  };
  std::vector<Run> runs = {
      {"classify (network alone)", s + " classify " + seq + cls_flags + t + " --out " + w + "/labels.csv", {}},
      {"map, labels.csv given", s + " map " + seq + " --labels " + w + "/labels.csv --out " + w + "/map-l" + t, {}},
      {"map --classifier", s + " map " + seq + inline_cls + " --out " + w + "/map-c" + t, {}},
      {"detect (network alone)", s + " detect " + seq + det_flags + t + " --out " + w + "/detections.csv", {}},
      {"map posts, detections given",
       s + " map " + seq + " --method posts --detections " + w + "/detections.csv --out " + w + "/map-p" + t, {}},
      {"map --detector", s + " map " + seq + inline_det + " --out " + w + "/map-d" + t, {}},
  };
  for (int r = 0; r < a.reps; ++r) {
    for (Run& run : runs) run.ms.push_back(TimeCommand(run.command));
  }
  const double frames = static_cast<double>(sequence.frames.size());
  std::printf("\nwhole commands on %s (%.0f frames, ICP poses, outputs written), median of %d interleaved runs\n",
              a.sequence.c_str(), frames, a.reps);
  std::printf("%-30s %-10s %-10s\n", "command", "s", "frames/s");
  std::map<std::string, double> fps;
  for (const Run& run : runs) {
    const double ms = Median(run.ms);
    fps[run.name] = 1000 * frames / ms;
    std::printf("%-30s %-10.2f %-10.1f\n", run.name.c_str(), ms / 1000, fps[run.name]);
  }
  const nlohmann::json det = ReadJson(w + "/map-d/summary.json"), cls = ReadJson(w + "/map-c/summary.json");
  const double det_share = det["network"]["network_ms"].get<double>() / det["time_ms"]["mapping_total"].get<double>();
  std::printf("\nmap --detector: %.2f x the network's own frames/s (target >= 0.9); network %.1f ms/frame inline, "
              "%.0f %% of the run's wall time\n",
              fps["map --detector"] / fps["detect (network alone)"],
              det["network"]["network_ms"].get<double>() / frames, 100 * det_share);
  std::printf("map --classifier: %.2f x the network's own frames/s (the classifier runs first: preselection needs "
              "every frame); network %.1f ms/frame\n",
              fps["map --classifier"] / fps["classify (network alone)"],
              cls["network"]["network_ms"].get<double>() / frames);
  cv::setNumThreads(a.threads);
  Reproduce(a.data, classifier, detector);
  return 0;
}
