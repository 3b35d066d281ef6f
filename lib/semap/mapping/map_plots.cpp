#include "semap/mapping/map_plots.hpp"

#include <algorithm>
#include <numeric>

#include "semap/base/parallel_for.hpp"
#include "semap/plots/profile_plot.hpp"

namespace semap {

TopdownData TopdownOf(const VoxelMap& map, const std::vector<std::string>& label_names, const LabelClouds& clouds,
                      const Trajectory& poses, WorldUp up, const std::vector<ObjectBox2D>& boxes, int threads) {
  TopdownData data;
  data.up = up;
  data.title = "Labeled map from above (looking down " + std::string(data.up == WorldUp::kPlusZ ? "-z" : "+y") +
               "; " + std::to_string(map.size()) + " voxels)";
  data.label_names = label_names;
  data.voxel_m = map.voxel_m();
  data.points_W.resize(map.size());
  data.labels.assign(map.size(), -1);
  ParallelFor(threads, map.size(), [&](int, size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) data.points_W[v] = map.Position(static_cast<uint32_t>(v));
  });
  // A voxel in several clouds (hysteresis) shows the smallest, most specific
  // one (of equal ones the first): the labels are painted largest first.
  std::vector<int> order(clouds.num_labels());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return clouds.PointCount(a) != clouds.PointCount(b) ? clouds.PointCount(a) > clouds.PointCount(b) : a > b;
  });
  const std::vector<std::vector<uint32_t>> members = clouds.Members();
  for (int l : order) {
    for (uint32_t v : members[l]) {
      if (v < map.size()) data.labels[v] = l;
    }
  }
  for (const StampedPose& pose : poses) data.trajectory_W.push_back(pose.T_W_C.translation().cast<float>());
  data.boxes = boxes;
  return data;
}

TopdownData TopdownOfRun(const MapRun& run, const PoseConfig& poses, const std::vector<ObjectBox2D>& boxes,
                         int threads) {
  const LabelingMethod& method = run.mapper.method();
  return TopdownOf(run.mapper.map(), method.label_names(), method.label_clouds(), run.result.poses,
                   WorldUpOfRun(poses.source, poses.initial_pose, run.result.poses), boxes, threads);
}

void WriteProfilePlot(const OutputDir& out, const MapRun& run) {
  SaveProfilePng(out.Path("profile.png"), run.mapper.method().Profile());
}

void WriteTopdownPlot(const OutputDir& out, const MapRun& run, const PoseConfig& poses,
                      const std::vector<ObjectBox2D>& boxes, int threads) {
  TopdownConfig config;
  config.threads = threads;
  SaveTopdownPng(out.Path("topdown.png"), TopdownOfRun(run, poses, boxes, threads), config);
}

}  // namespace semap
