// The pictures of a `semap map` result: profile.png (the labeling method's
// per-frame figures, plots/profile_plot.hpp) and topdown.png (the labeled
// map from above with the camera path, plots/topdown_plot.hpp). Up is +z,
// or -y for ICP with --initial-pose identity (plots/world_view.hpp).
#pragma once

#include <vector>

#include "semap/io/atomic_file.hpp"
#include "semap/mapping/pipeline.hpp"
#include "semap/plots/topdown_plot.hpp"

namespace semap {

/// The top-down view's input: every map voxel, labeled with the smallest
/// label cloud that holds it (hysteresis clouds overlap; -1 for none), the
/// integrated cameras' positions and `boxes` (object boxes; may be empty).
/// The voxels' positions are found on `threads` threads.
TopdownData TopdownOf(const VoxelMap& map, const std::vector<std::string>& label_names, const LabelClouds& clouds,
                      const Trajectory& poses, WorldUp up, const std::vector<ObjectBox2D>& boxes = {},
                      int threads = 1);
TopdownData TopdownOfRun(const MapRun& run, const PoseConfig& poses, const std::vector<ObjectBox2D>& boxes = {},
                         int threads = 1);

/// Writes profile.png (the method's profile) into `out`, atomically.
void WriteProfilePlot(const OutputDir& out, const MapRun& run);
/// Writes topdown.png (the labeled map seen from above with `boxes`) into
/// `out`, atomically; the passes over the voxels on `threads` threads.
void WriteTopdownPlot(const OutputDir& out, const MapRun& run, const PoseConfig& poses,
                      const std::vector<ObjectBox2D>& boxes, int threads = 1);

}  // namespace semap
