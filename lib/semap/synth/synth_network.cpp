#include "semap/synth/synth_network.hpp"

#include <algorithm>
#include <cmath>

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

}  // namespace

std::mt19937_64 SynthStream(uint64_t seed, int frame, int purpose) {
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32),
                    static_cast<uint32_t>(frame), static_cast<uint32_t>(purpose)};
  return std::mt19937_64(seq);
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
  std::mt19937_64 rng = SynthStream(seed, -1, 1);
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

}  // namespace semap
