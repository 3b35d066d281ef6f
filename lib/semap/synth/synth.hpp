// Synthetic RGB-D sequences with ground truth: renders a SynthScene along a
// trajectory into the TUM RGB-D layout semap reads (rgb/, depth/, rgb.txt,
// depth.txt, groundtruth.txt, camera.yaml), plus the outputs of a simulated
// image classifier (labels.csv), a simulated object detector
// (detections.csv), the labeled ground-truth surface (gt_labels.pcd +
// gt_classes.txt, line 0 = background) and its object instances
// (gt_objects.json). Deterministic for a given seed. The
// simulated networks: synth_network.hpp; the ground truth: synth_ground_truth.hpp.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "semap/io/camera.hpp"
#include "semap/synth/synth_ground_truth.hpp"
#include "semap/synth/synth_network.hpp"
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

/// What WriteSynthSequence produced.
struct SynthReport {
  int frames = 0;
  int width = 0, height = 0;
  size_t gt_points = 0;
  size_t gt_objects = 0;  ///< observed object instances (gt_objects.json)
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
