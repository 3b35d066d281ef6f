#include "semap/synth/synth.hpp"

#include <opencv2/imgcodecs.hpp>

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
#include "semap/io/trajectory.hpp"

namespace semap {

namespace {

// ImageNet-like labels the simulated classifier spreads probability over.
const char* const kDistractors[] = {
    "window shade", "radiator", "shoji", "switch", "envelope", "wardrobe", "desktop computer",
    "screen", "television", "sliding door", "dishwasher", "washbasin", "printer", "laptop",
    "notebook", "home theater", "entertainment center", "china cabinet", "medicine chest",
    "chiffonier", "bannister", "space heater", "lampshade", "table lamp", "studio couch",
    "folding chair", "rocking chair", "barber chair", "throne", "dining table", "pool table",
    "library", "bookshop", "window screen", "prison", "wall clock", "analog clock", "digital clock",
    "loudspeaker", "computer keyboard", "mouse", "typewriter keyboard", "space bar",
    "crossword puzzle", "binder", "paper towel", "toilet tissue", "plate rack", "stove",
    "rotisserie", "toaster", "espresso maker", "coffee mug", "water bottle", "water jug",
    "pop bottle", "beer bottle", "wine bottle", "vase", "pot", "bucket", "plastic bag",
    "shopping basket", "hamper", "crate", "carton", "packet", "pencil box", "ballpoint",
    "fountain pen", "rubber eraser", "paintbrush", "broom", "vacuum", "iron", "electric fan",
    "joystick", "remote control", "cellular telephone", "dial telephone", "pay-phone", "hard disc",
    "modem", "projector", "cassette player", "CD player", "tape player", "radio", "iPod",
    "oscilloscope", "scale", "safe", "vending machine", "cash machine", "jigsaw puzzle", "quilt",
    "pillow", "four-poster", "cradle", "bath towel", "shower curtain", "theater curtain", "doormat",
    "prayer rug", "park bench", "tench", "goldfish", "great white shark", "hen", "ostrich",
    "tabby", "golden retriever", "garden spider", "lakeside", "seashore", "volcano", "alp",
    "daisy", "mushroom", "banana", "pizza", "ice cream"};

// Distractors that show up in every frame of an indoor sequence (the paper
// removed such labels by hand): fixed logit biases.
const std::pair<const char*, double> kScenePriors[] = {
    {"window shade", 1.6}, {"radiator", 1.3}, {"shoji", 1.2}, {"switch", 1.0}, {"envelope", 0.8}};

/// Look-alike confusions: evidence for `from` also raises `to` by `weight` x
/// ClassifierModel::confusion (Escalona et al. Sec. IV: door / file cabinet,
/// monitor / microwave).
struct Confusion {
  const char* from;
  const char* to;
  double weight;
};
const Confusion kConfusions[] = {
    {"door", "file cabinet", 1.0},     {"file cabinet", "door", 1.0},
    {"monitor", "microwave", 1.0},     {"microwave", "monitor", 1.0},
    {"monitor", "screen", 0.8},        {"monitor", "television", 0.6},
    {"monitor", "desktop computer", 0.5}, {"door", "sliding door", 0.7},
    {"refrigerator", "wardrobe", 0.4}, {"chair", "folding chair", 0.5},
    {"chair", "rocking chair", 0.3},   {"sofa", "studio couch", 0.7},
    {"table", "dining table", 0.7},    {"table", "desk", 0.3},
    {"desk", "table", 0.3},            {"bookcase", "library", 0.5},
    {"bookcase", "bookshop", 0.4},     {"trash can", "bucket", 0.4}};

/// ImageNet networks respond to small but distinctive objects (screens,
/// appliances) more than their image share suggests.
double Salience(const std::string& label) {
  static const std::pair<const char*, double> kSalience[] = {
      {"monitor", 1.4}, {"microwave", 1.6}, {"trash can", 1.4}, {"chair", 1.3}, {"table", 1.3}, {"desk", 1.2}};
  for (const auto& [name, value] : kSalience) {
    if (label == name) return value;
  }
  return 1.0;
}

/// Detector label swaps (same pairs as the paper's classifier confusions).
const std::pair<const char*, const char*> kDetectorSwaps[] = {
    {"door", "file cabinet"}, {"file cabinet", "door"}, {"monitor", "microwave"}, {"microwave", "monitor"}};

int IndexOf(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

/// An independent random stream per (seed, frame, purpose), so results do
/// not depend on the order of the calls.
std::mt19937_64 Stream(uint64_t seed, int frame, int purpose) {
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32),
                    static_cast<uint32_t>(frame), static_cast<uint32_t>(purpose)};
  return std::mt19937_64(seq);
}

double Ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

void WriteImage(const std::string& path, const cv::Mat& image, int png_compression) {
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, png_compression};
  bool ok = false;
  try {
    ok = cv::imwrite(path, image, params);
  } catch (const cv::Exception& e) {
    throw Error("cannot write " + path + ": " + e.what());
  }
  if (!ok) throw Error("cannot write " + path);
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
  if (c.frames < 0) throw UsageError("--frames", "must be at least 1");
  if (c.width < 16 || c.height < 12 || c.width > 4096 || c.height > 4096) {
    throw UsageError("--size", "image size must be between 16x12 and 4096x4096");
  }
  if (!(c.rate_hz > 0.0)) throw UsageError("rate_hz", "must be positive");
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

std::vector<std::string> ClassifierLabels(const SynthScene& scene) {
  std::vector<std::string> labels(scene.classes.begin() + 1, scene.classes.end());
  for (const char* name : kDistractors) {
    if (IndexOf(labels, name) < 0) labels.push_back(name);
  }
  return labels;
}

std::vector<double> DistractorBias(const SynthScene& scene, uint64_t seed) {
  const std::vector<std::string> labels = ClassifierLabels(scene);
  std::vector<double> bias(labels.size(), 0.0);
  std::mt19937_64 rng = Stream(seed, -1, 1);
  std::normal_distribution<double> gauss(-0.5, 0.4);
  const size_t objects = scene.classes.size() - 1;
  for (size_t i = objects; i < labels.size(); ++i) bias[i] = gauss(rng);
  for (const auto& [name, value] : kScenePriors) {
    const int i = IndexOf(labels, name);
    if (i >= static_cast<int>(objects)) bias[i] = value;
  }
  return bias;
}

ClassVisibility MeasureVisibility(const SynthScene& scene, const cv::Mat& objects) {
  const size_t n = scene.classes.size();
  ClassVisibility vis;
  vis.pixels.assign(n, 0);
  vis.centrality.assign(n, 0.0);
  std::vector<double> sum_u(n, 0.0), sum_v(n, 0.0);
  for (int v = 0; v < objects.rows; ++v) {
    const int* row = objects.ptr<int>(v);
    for (int u = 0; u < objects.cols; ++u) {
      const int label = row[u] < 0 ? 0 : scene.objects[row[u]].label;
      ++vis.pixels[label];
      sum_u[label] += u;
      sum_v[label] += v;
    }
  }
  const double cu = 0.5 * (objects.cols - 1), cv_ = 0.5 * (objects.rows - 1);
  const double half_diagonal = std::hypot(cu, cv_);
  for (size_t c = 0; c < n; ++c) {
    if (vis.pixels[c] == 0) continue;
    const double du = sum_u[c] / vis.pixels[c] - cu, dv = sum_v[c] / vis.pixels[c] - cv_;
    vis.centrality[c] = std::max(0.0, 1.0 - std::hypot(du, dv) / half_diagonal);
  }
  return vis;
}

std::vector<double> SimulateClassifier(const SynthScene& scene, const ClassVisibility& vis,
                                       const std::vector<double>& distractor_bias,
                                       const ClassifierModel& model, std::mt19937_64& rng) {
  const std::vector<std::string> labels = ClassifierLabels(scene);
  const size_t objects = scene.classes.size() - 1;
  double total_pixels = 0.0;
  for (int p : vis.pixels) total_pixels += p;
  // Evidence of each object class: visible fraction, weighted by centrality.
  std::vector<double> evidence(labels.size(), 0.0);
  for (size_t i = 0; i < objects; ++i) {
    const double fraction = total_pixels > 0 ? vis.pixels[i + 1] / total_pixels : 0.0;
    evidence[i] = Salience(labels[i]) * std::pow(fraction, model.size_exponent) *
                  (0.35 + 0.65 * vis.centrality[i + 1]);
  }
  std::uniform_real_distribution<double> jitter(0.5, 1.5);
  std::vector<double> confused = evidence;
  for (const Confusion& c : kConfusions) {
    const int from = IndexOf(labels, c.from), to = IndexOf(labels, c.to);
    if (from < 0 || to < 0 || from >= static_cast<int>(objects)) continue;
    confused[to] += model.confusion * c.weight * jitter(rng) * evidence[from];
  }
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> logits(labels.size());
  for (size_t i = 0; i < labels.size(); ++i) {
    const double sigma = i < objects ? model.logit_noise : model.distractor_noise;
    logits[i] = distractor_bias[i] + model.gain * confused[i] + sigma * noise(rng);
  }
  // Softmax.
  const double top = *std::max_element(logits.begin(), logits.end());
  double sum = 0.0;
  for (double& l : logits) sum += (l = std::exp(l - top));
  for (double& l : logits) l /= sum;
  return logits;
}

std::vector<BoxDetection> SimulateDetections(const SynthScene& scene, const cv::Mat& objects,
                                          std::mt19937_64& rng) {
  const int n = static_cast<int>(scene.objects.size());
  const double image_pixels = static_cast<double>(objects.rows) * objects.cols;
  std::vector<int> count(n, 0), u_lo(n, objects.cols), u_hi(n, -1), v_lo(n, objects.rows), v_hi(n, -1);
  for (int v = 0; v < objects.rows; ++v) {
    const int* row = objects.ptr<int>(v);
    for (int u = 0; u < objects.cols; ++u) {
      const int o = row[u];
      if (o < 0) continue;
      ++count[o];
      u_lo[o] = std::min(u_lo[o], u), u_hi[o] = std::max(u_hi[o], u);
      v_lo[o] = std::min(v_lo[o], v), v_hi[o] = std::max(v_hi[o], v);
    }
  }
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const float x_max_image = static_cast<float>(objects.cols - 1);
  const float y_max_image = static_cast<float>(objects.rows - 1);
  auto clamp_box = [&](BoxDetection& d) {
    d.x_min = std::clamp(d.x_min, 0.0f, x_max_image), d.x_max = std::clamp(d.x_max, 0.0f, x_max_image);
    d.y_min = std::clamp(d.y_min, 0.0f, y_max_image), d.y_max = std::clamp(d.y_max, 0.0f, y_max_image);
    if (d.x_min > d.x_max) std::swap(d.x_min, d.x_max);
    if (d.y_min > d.y_max) std::swap(d.y_min, d.y_max);
    // Boxes keep at least one pixel of extent (readers require min < max).
    if (d.x_max - d.x_min < 1.0f) d.x_min = std::min(d.x_min, x_max_image - 1.0f), d.x_max = d.x_min + 1.0f;
    if (d.y_max - d.y_min < 1.0f) d.y_min = std::min(d.y_min, y_max_image - 1.0f), d.y_max = d.y_min + 1.0f;
  };
  std::vector<BoxDetection> detections;
  const double min_pixels = std::max(30.0, 0.002 * image_pixels);
  for (int o = 0; o < n; ++o) {
    // Draw every random number for every object, so that one object's
    // visibility does not shift the others' random choices.
    const double r_miss = uniform(rng), r_swap = uniform(rng), r_score = gauss(rng);
    const double jx0 = gauss(rng), jy0 = gauss(rng), jx1 = gauss(rng), jy1 = gauss(rng);
    if (count[o] < min_pixels) continue;
    const double fraction = count[o] / image_pixels;
    const double p_miss = 0.08 + 0.5 * std::exp(-fraction / 0.01);
    if (r_miss < p_miss) continue;
    BoxDetection d;
    d.label = scene.classes[scene.objects[o].label];
    double score = 0.5 + 0.35 * std::min(1.0, fraction / 0.05) + 0.08 * r_score;
    for (const auto& [from, to] : kDetectorSwaps) {
      if (d.label == from && IndexOf(scene.classes, to) > 0 && r_swap < 0.12) {
        d.label = to;
        score -= 0.15;
        break;
      }
    }
    d.score = static_cast<float>(std::clamp(score, 0.05, 1.0));
    const double w = u_hi[o] - u_lo[o] + 1, h = v_hi[o] - v_lo[o] + 1;
    d.x_min = static_cast<float>(u_lo[o] + 0.04 * w * jx0);
    d.y_min = static_cast<float>(v_lo[o] + 0.04 * h * jy0);
    d.x_max = static_cast<float>(u_hi[o] + 0.04 * w * jx1);
    d.y_max = static_cast<float>(v_hi[o] + 0.04 * h * jy1);
    clamp_box(d);
    detections.push_back(d);
  }
  // Occasional false positive: a random class in a random box.
  if (uniform(rng) < 0.25 && scene.classes.size() > 1) {
    BoxDetection d;
    const int label = 1 + static_cast<int>(uniform(rng) * (scene.classes.size() - 1)) %
                              static_cast<int>(scene.classes.size() - 1);
    d.label = scene.classes[label];
    d.score = static_cast<float>(0.05 + 0.4 * uniform(rng));
    const double w = (0.1 + 0.3 * uniform(rng)) * objects.cols, h = (0.1 + 0.3 * uniform(rng)) * objects.rows;
    d.x_min = static_cast<float>(uniform(rng) * (objects.cols - w));
    d.y_min = static_cast<float>(uniform(rng) * (objects.rows - h));
    d.x_max = static_cast<float>(d.x_min + w);
    d.y_max = static_cast<float>(d.y_min + h);
    clamp_box(d);
    detections.push_back(d);
  }
  return detections;
}

GroundTruthSurface::GroundTruthSurface(double voxel_m) : voxel_m_(voxel_m), blocks_(1 << 14) {
  if (!(voxel_m > 0.0)) throw UsageError("--gt-voxel", "must be positive");
}

bool GroundTruthSurface::Insert(uint64_t key) {
  // Blocks of 4x4x4 voxels share one hash entry with a 64-bit occupancy mask:
  // neighbouring pixels fall into the same few blocks, which stay in cache.
  const uint64_t i = key >> 42 & 0x1FFFFF, j = key >> 21 & 0x1FFFFF, k = key & 0x1FFFFF;
  const uint64_t block_key = 1ull << 63 | (i >> 2) << 38 | (j >> 2) << 19 | (k >> 2);
  const uint64_t bit = 1ull << ((i & 3) | (j & 3) << 2 | (k & 3) << 4);
  if (2 * (used_ + 1) > blocks_.size()) {
    std::vector<Block> old(blocks_.size() * 2);
    old.swap(blocks_);
    used_ = 0;
    for (const Block& b : old) {
      if (b.key != 0) *FindOrAddBlock(b.key) = b;
    }
  }
  Block* block = FindOrAddBlock(block_key);
  if (block->mask & bit) return false;
  block->mask |= bit;
  return true;
}

GroundTruthSurface::Block* GroundTruthSurface::FindOrAddBlock(uint64_t block_key) {
  const size_t mask = blocks_.size() - 1;
  uint64_t h = block_key ^ (block_key >> 33);  // mix all three axes into the low bits
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  for (size_t slot = h & mask;; slot = (slot + 1) & mask) {
    Block& b = blocks_[slot];
    if (b.key == block_key) return &b;
    if (b.key == 0) {
      b.key = block_key;
      ++used_;
      return &b;
    }
  }
}

void GroundTruthSurface::Add(const RenderedView& view, const cv::Mat& labels, const cv::Mat& sensor_depth,
                             const Intrinsics& k, const Eigen::Isometry3d& T_W_C) {
  const Eigen::Matrix3f R = T_W_C.linear().cast<float>();
  const Eigen::Vector3f t = T_W_C.translation().cast<float>();
  const double inv = 1.0 / voxel_m_;
  row_keys_.assign(view.depth_m.cols, 0);
  for (int v = 0; v < view.depth_m.rows; ++v) {
    const float* z_row = view.depth_m.ptr<float>(v);
    const uint16_t* d_row = sensor_depth.ptr<uint16_t>(v);
    const int* l_row = labels.ptr<int>(v);
    uint64_t previous_key = 0;  // neighbouring pixels often share a voxel
    uint64_t* above = row_keys_.data();
    for (int u = 0; u < view.depth_m.cols; ++u) {
      if (d_row[u] == 0) continue;
      const float z = z_row[u];
      const Eigen::Vector3f p_C(static_cast<float>((u - k.cx) / k.fx) * z,
                                static_cast<float>((v - k.cy) / k.fy) * z, z);
      const Eigen::Vector3f p_W = R * p_C + t;
      // 21 bits per axis, offset so that the packed key is never 0.
      uint64_t key = 0;
      for (int i = 0; i < 3; ++i) {
        const int64_t cell = static_cast<int64_t>(std::floor(p_W[i] * inv)) + (1 << 20);
        key = key << 21 | (static_cast<uint64_t>(cell) & 0x1FFFFF);
      }
      key |= 1ull << 63;
      // Keys remembered here are in the set already, so skipping them is exact.
      const bool repeat = key == previous_key || key == above[u];
      previous_key = key;
      above[u] = key;
      if (repeat) continue;
      if (!Insert(key)) continue;
      pcl::PointXYZL p;
      p.x = p_W.x(), p.y = p_W.y(), p.z = p_W.z();
      p.label = static_cast<uint32_t>(l_row[u]);
      cloud_.push_back(p);
    }
  }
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
  std::mt19937_64 sensor_rng = Stream(c.config.seed, index, 2);
  frame.depth = SimulateDepth(view, c.config.sensor, c.intrinsics.depth_scale, sensor_rng);
  report.sensor_ms += Ms(t);

  t = std::chrono::steady_clock::now();
  const cv::Mat objects = ObjectImage(c.scene, view);
  surface.Add(view, LabelImage(c.scene, view), frame.depth, c.intrinsics, pose.T_W_C);
  std::mt19937_64 classifier_rng = Stream(c.config.seed, index, 3);
  frame.probabilities =
      SimulateClassifier(c.scene, MeasureVisibility(c.scene, objects), c.bias, c.classifier, classifier_rng);
  std::mt19937_64 detector_rng = Stream(c.config.seed, index, 4);
  frame.detections = SimulateDetections(c.scene, objects, detector_rng);
  std::mt19937_64 time_rng = Stream(c.config.seed, index, 5);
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
    WriteImage((out / FrameName("rgb", i)).string(), frame.color, config.png_compression);
    WriteImage((out / FrameName("depth", i)).string(), frame.depth, config.png_compression);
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
  report.write_ms += Ms(t);
  report.gt_points = surface.cloud().size();
  report.total_ms = Ms(start);
  return report;
}

}  // namespace semap
