// Network front-end benchmark: frames/s of SqueezeNet 1.0 (227x227) and
// Yolo-Fastest 1.1-xl (320x320) alone (forward passes on decoded frames, 1
// and 2 OpenCV threads), then whole commands as a user runs them, repeated
// and interleaved, medians: semap classify / detect (the network alone, files
// written), semap map with the network's CSV (the mapping alone), and semap
// map --classifier / --detector (the network inline), with the share of the
// inline run's time spent in the network (summary.json).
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
  return 0;
}
