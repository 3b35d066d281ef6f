// Synthetic RGB-D sequences with ground truth: renders a SynthScene along a
// trajectory into the TUM RGB-D layout semap reads (rgb/, depth/, rgb.txt,
// depth.txt, groundtruth.txt, camera.yaml), plus the outputs of a simulated
// image classifier (labels.csv), a simulated object detector
// (detections.csv) and the labeled ground-truth surface (gt_labels.pcd +
// gt_classes.txt, line 0 = background). Deterministic for a given seed.
#pragma once

#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <random>
#include <string>
#include <vector>

#include "semap/io/camera.hpp"
#include "semap/io/detections.hpp"
#include "semap/synth/synth_render.hpp"
#include "semap/synth/synth_scene.hpp"

namespace semap {

struct SynthConfig {
  std::string scene = "office";     ///< a name of SceneNames()
  std::string trajectory = "spin";  ///< a name of TrajectoryNames()
  int frames = 0;                   ///< number of frames; 0 = DefaultFrames(trajectory)
  int width = 640;                  ///< image width [px]
  int height = 480;                 ///< image height [px]
  uint64_t seed = 1;                ///< seeds every random choice
  double t0_s = 1000.0;             ///< time of the first color frame [s]
  double rate_hz = 30.0;            ///< frame rate [Hz]
  double max_depth_lag_s = 0.006;   ///< depth frame time = color time + U(0, this) [s]
  double gt_voxel_m = 0.01;         ///< ground-truth surface voxel size, 0.001 .. 1 [m]
  int png_compression = 3;          ///< zlib level of the PNG images (0..9)
  int threads = 2;                  ///< render threads
  DepthSensorModel sensor;
};

/// Throws UsageError naming the flag (--size, --frames, --scene, ...).
void Validate(const SynthConfig& config);

/// The default 640x480 camera (fx = fy = 525, principal point at the image
/// centre) scaled to width x height; depth_scale 5000 as TUM.
Intrinsics SynthIntrinsics(int width, int height);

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

/// Accumulates the noise-free surface points seen in the frames, one point
/// and label per voxel (the first one observed).
class GroundTruthSurface {
 public:
  explicit GroundTruthSurface(double voxel_m);
  /// Adds pixels where `sensor_depth` (CV_16UC1) has a reading, at their
  /// true depth, labels from `labels` (CV_32SC1).
  void Add(const RenderedView& view, const cv::Mat& labels, const cv::Mat& sensor_depth,
           const Intrinsics& intrinsics, const Eigen::Isometry3d& T_W_C);
  const pcl::PointCloud<pcl::PointXYZL>& cloud() const { return cloud_; }

 private:
  struct Block {
    uint64_t key = 0;   ///< packed 4x4x4 block coordinates; 0 = empty slot
    uint64_t mask = 0;  ///< occupied voxels of the block
  };
  /// Marks the voxel (21-bit packed cell key); false if it was occupied.
  bool Insert(uint64_t key);
  Block* FindOrAddBlock(uint64_t block_key);

  double voxel_m_;
  std::vector<Block> blocks_;  ///< open addressing hash table
  size_t used_ = 0;
  std::vector<uint64_t> row_keys_;  ///< voxel of each pixel of the previous row (skips repeats)
  pcl::PointCloud<pcl::PointXYZL> cloud_;
};

/// What WriteSynthSequence produced.
struct SynthReport {
  int frames = 0;
  int width = 0, height = 0;
  size_t gt_points = 0;
  size_t detections = 0;
  double render_ms = 0.0;  ///< total ray casting time [ms]
  double sensor_ms = 0.0;  ///< total depth simulation time [ms]
  double annotate_ms = 0.0;  ///< total labels, ground truth, classifier and detector time [ms]
  double write_ms = 0.0;   ///< total image encoding and file writing time [ms]
  double total_ms = 0.0;
  std::vector<std::string> classes;  ///< gt_classes.txt
};

/// Renders the sequence of `config` into the existing directory `dir`.
/// `on_frame(done, total)` is called after each frame. Throws UsageError on
/// an invalid config, Error when a file cannot be written.
SynthReport WriteSynthSequence(const std::string& dir, const SynthConfig& config,
                               const std::function<void(int, int)>& on_frame = {});

}  // namespace semap
