// Simulated network outputs for synthetic sequences: an ImageNet-like image
// classifier (softmax over the scene's classes and distractor labels) and an
// object detector (boxes from the object masks), both driven by what each
// frame's object image shows. Deterministic for given random streams.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "semap/io/detections.hpp"
#include "semap/synth/synth_scene.hpp"

namespace semap {

/// An independent random stream per (seed, frame, purpose), so results do
/// not depend on the order of the calls.
std::mt19937_64 SynthStream(uint64_t seed, int frame, int purpose);

/// Label columns of the simulated classifier: the scene's object classes
/// (classes[1..]) followed by ImageNet-like distractor names; >= 100 labels.
std::vector<std::string> ClassifierLabels(const SynthScene& scene);

/// How much of the image each class covers and where, from an ObjectImage.
struct ClassVisibility {
  std::vector<int> pixels;          ///< per scene class (index into scene.classes)
  std::vector<double> centrality;   ///< 1 at the image centre .. 0 at a corner, per class
};
ClassVisibility MeasureVisibility(const SynthScene& scene, const cv::Mat& objects);

/// Simulated image classifier (Escalona et al. Sec. III-B uses an ImageNet
/// network): a softmax over ClassifierLabels(scene) whose logit for an object
/// class grows with salience x (visible fraction)^0.4 x centrality; look-alike classes
/// (door / file cabinet, monitor / microwave, as the paper reports) receive
/// part of each other's evidence; distractors have fixed per-label biases.
/// Gaussian logit noise. The result sums to 1.
struct ClassifierModel {
  double gain = 12.0;              ///< logit per unit of evidence
  double size_exponent = 0.4;      ///< evidence grows as (visible fraction)^exponent
  double logit_noise = 0.35;       ///< sigma of the per-frame logit noise
  double confusion = 0.45;         ///< share of evidence passed to a look-alike class
  double distractor_noise = 0.5;   ///< sigma of distractor logits
};
std::vector<double> SimulateClassifier(const SynthScene& scene, const ClassVisibility& visibility,
                                       const std::vector<double>& distractor_bias,
                                       const ClassifierModel& model, std::mt19937_64& rng);

/// Fixed logit bias of every label of ClassifierLabels (0 for object classes).
std::vector<double> DistractorBias(const SynthScene& scene, uint64_t seed);

/// Boxes from the object masks (objects with >= 0.2 % of the image or 30
/// pixels), with jitter, misses (more for small objects), look-alike label
/// confusions and occasional false positives; all boxes inside the image.
std::vector<BoxDetection> SimulateDetections(const SynthScene& scene, const cv::Mat& objects,
                                          std::mt19937_64& rng);

}  // namespace semap
