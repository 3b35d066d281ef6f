#include "semap/synth/synth.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <sstream>

#include "semap/io/atomic_file.hpp"
#include "semap/base/error.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/io/image_file.hpp"
#include "semap/io/trajectory.hpp"

namespace semap {

namespace {

double Ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}


std::string FrameName(const char* folder, int index) {
  char name[64];
  std::snprintf(name, sizeof name, "%s/%06d.png", folder, index);
  return name;
}

std::string Fixed(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

}  // namespace

void Validate(const SynthConfig& c) {
  MakeScene(c.scene);  // throws UsageError("--scene") for an unknown name
  if (c.trajectory != "spin" && c.trajectory != "walk") {
    throw UsageError("--trajectory", "unknown trajectory '" + c.trajectory + "' (known: spin, walk)");
  }
  // Bounded before anything is allocated: 100 000 frames of 640x480 are about 90 GB of PNGs.
  constexpr int kMaxFrames = 100000;
  if (c.frames < 0 || c.frames > kMaxFrames) throw UsageError("--frames", "must be in [1, 100000]");
  if (c.width < 16 || c.height < 12 || c.width > 4096 || c.height > 4096) {
    throw UsageError("--size", "image size must be between 16x12 and 4096x4096");
  }
  if (!(c.rate_hz >= 0.1 && c.rate_hz <= 1000.0)) throw UsageError("--rate", "must be in [0.1, 1000] Hz");
  if (!(c.max_depth_lag_s >= 0.0 && c.max_depth_lag_s < 0.5 / c.rate_hz)) {
    throw UsageError("max_depth_lag_s", "must be >= 0 and below half a frame period");
  }
  if (!(c.gt_voxel_m >= 0.001 && c.gt_voxel_m <= 1.0)) throw UsageError("--gt-voxel", "must be in [0.001, 1] m");
  if (c.png_compression < 0 || c.png_compression > 9) throw UsageError("png_compression", "must be 0..9");
  if (c.threads < 1) throw UsageError("threads", "must be at least 1");
  Validate(c.sensor);
}

Intrinsics SynthIntrinsics(int width, int height) {
  Intrinsics k;
  k.fx = 525.0 * width / 640.0;
  k.fy = 525.0 * height / 480.0;
  k.cx = 0.5 * width - 0.5;
  k.cy = 0.5 * height - 0.5;
  k.width = width;
  k.height = height;
  k.depth_scale = 5000.0;
  return k;
}

namespace {

namespace fs = std::filesystem;

/// What one frame produces besides its ground-truth points.
struct SynthFrame {
  cv::Mat color;              ///< CV_8UC3 BGR
  cv::Mat depth;              ///< CV_16UC1 sensor depth
  double depth_time_s = 0.0;  ///< [s]
  std::vector<double> probabilities;
  std::vector<BoxDetection> detections;
};

/// Everything the frame loop needs that does not change between frames.
struct SynthContext {
  SynthConfig config;
  SynthScene scene;
  Intrinsics intrinsics;
  std::vector<double> bias;
  ClassifierModel classifier;
};

/// Render -> sensor -> ground truth, classifier and detector, each timed.
SynthFrame SimulateFrame(const SynthContext& c, int index, const StampedPose& pose, GroundTruthSurface& surface,
                         SynthReport& report) {
  SynthFrame frame;
  auto t = std::chrono::steady_clock::now();
  const RenderedView view = RenderView(c.scene, c.intrinsics, pose.T_W_C, c.config.threads);
  frame.color = view.color;
  report.render_ms += Ms(t);

  t = std::chrono::steady_clock::now();
  std::mt19937_64 sensor_rng = SynthStream(c.config.seed, index, 2);
  frame.depth = SimulateDepth(view, c.config.sensor, c.intrinsics.depth_scale, sensor_rng);
  report.sensor_ms += Ms(t);

  t = std::chrono::steady_clock::now();
  const cv::Mat objects = ObjectImage(c.scene, view);
  surface.Add(view, LabelImage(c.scene, view), objects, frame.depth, c.intrinsics, pose.T_W_C);
  std::mt19937_64 classifier_rng = SynthStream(c.config.seed, index, 3);
  frame.probabilities =
      SimulateClassifier(c.scene, MeasureVisibility(c.scene, objects), c.bias, c.classifier, classifier_rng);
  std::mt19937_64 detector_rng = SynthStream(c.config.seed, index, 4);
  frame.detections = SimulateDetections(c.scene, objects, detector_rng);
  std::mt19937_64 time_rng = SynthStream(c.config.seed, index, 5);
  frame.depth_time_s = pose.timestamp + std::uniform_real_distribution<double>(0.0, c.config.max_depth_lag_s)(time_rng);
  report.annotate_ms += Ms(t);
  return frame;
}

/// The text files of a sequence, one row per frame.
class SequenceText {
 public:
  SequenceText(const SynthContext& c, const std::vector<std::string>& labels) {
    const std::string about = "# synthetic scene '" + c.scene.name + "', trajectory '" + c.config.trajectory +
                              "', seed " + std::to_string(c.config.seed) + "\n# timestamp filename\n";
    rgb_ << "# color images\n" << about;
    depth_ << "# depth maps\n" << about;
    labels_ << "timestamp";
    for (const std::string& l : labels) labels_ << ',' << l;
    labels_ << '\n';
    detections_ << "timestamp,label,score,x_min,y_min,x_max,y_max\n";
  }

  void Append(int index, double time_s, const SynthFrame& frame) {
    const std::string stamp = Fixed(time_s, 6);
    rgb_ << stamp << ' ' << FrameName("rgb", index) << '\n';
    depth_ << Fixed(frame.depth_time_s, 6) << ' ' << FrameName("depth", index) << '\n';
    labels_ << stamp;
    char buf[32];
    for (double p : frame.probabilities) {
      std::snprintf(buf, sizeof buf, ",%.6g", p);
      labels_ << buf;
    }
    labels_ << '\n';
    for (const BoxDetection& d : frame.detections) {
      detections_ << stamp << ',' << d.label << ',' << Fixed(d.score, 4) << ',' << Fixed(d.x_min, 1) << ','
                  << Fixed(d.y_min, 1) << ',' << Fixed(d.x_max, 1) << ',' << Fixed(d.y_max, 1) << '\n';
    }
  }

  void Write(const fs::path& dir) const {
    WriteTextAtomic((dir / "rgb.txt").string(), rgb_.str());
    WriteTextAtomic((dir / "depth.txt").string(), depth_.str());
    WriteTextAtomic((dir / "labels.csv").string(), labels_.str());
    WriteTextAtomic((dir / "detections.csv").string(), detections_.str());
  }

 private:
  std::ostringstream rgb_, depth_, labels_, detections_;
};

}  // namespace

SynthReport WriteSynthSequence(const std::string& dir, const SynthConfig& config,
                               const std::function<void(int, int)>& on_frame) {
  Validate(config);
  const auto start = std::chrono::steady_clock::now();
  SynthContext c;
  c.config = config;
  if (c.config.frames == 0) c.config.frames = DefaultFrames(config.trajectory);
  c.scene = MakeScene(config.scene);
  c.intrinsics = SynthIntrinsics(config.width, config.height);
  c.bias = DistractorBias(c.scene, config.seed);
  const Trajectory trajectory =
      MakeTrajectory(c.scene, config.trajectory, c.config.frames, config.t0_s, config.rate_hz);
  const fs::path out(dir);
  for (const char* sub : {"rgb", "depth"}) {
    std::error_code ec;
    fs::create_directories(out / sub, ec);
    if (ec) throw Error("cannot create " + (out / sub).string() + ": " + ec.message());
  }

  SynthReport report;
  report.frames = c.config.frames;
  report.width = c.intrinsics.width;
  report.height = c.intrinsics.height;
  report.classes = c.scene.classes;
  GroundTruthSurface surface(config.gt_voxel_m);
  SequenceText text(c, ClassifierLabels(c.scene));
  for (int i = 0; i < c.config.frames; ++i) {
    const SynthFrame frame = SimulateFrame(c, i, trajectory[i], surface, report);
    const auto t = std::chrono::steady_clock::now();
    WritePngAtomic((out / FrameName("rgb", i)).string(), frame.color, config.png_compression, PngFilter::kAdaptive);
    WritePngAtomic((out / FrameName("depth", i)).string(), frame.depth, config.png_compression, PngFilter::kAdaptive);
    report.write_ms += Ms(t);
    text.Append(i, trajectory[i].timestamp, frame);
    report.detections += frame.detections.size();
    if (on_frame) on_frame(i + 1, c.config.frames);
  }

  const auto t = std::chrono::steady_clock::now();
  text.Write(out);
  WriteTumTrajectory((out / "groundtruth.txt").string(), trajectory);
  SaveIntrinsics((out / "camera.yaml").string(), c.intrinsics);
  std::string classes_txt;
  for (const std::string& name : c.scene.classes) classes_txt += name + '\n';
  WriteTextAtomic((out / "gt_classes.txt").string(), classes_txt);
  SavePcd((out / "gt_labels.pcd").string(), surface.cloud());
  const GroundTruthObjects objects = ObservedObjects(c.scene, surface);
  WriteGroundTruthObjectsJson((out / "gt_objects.json").string(), objects);
  report.write_ms += Ms(t);
  report.gt_points = surface.cloud().size();
  report.gt_objects = objects.objects.size();
  report.total_ms = Ms(start);
  return report;
}

}  // namespace semap
