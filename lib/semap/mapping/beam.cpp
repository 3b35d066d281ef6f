#include "semap/mapping/beam.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace semap {

int64_t CastBeam(const VoxelMap& map_W, const Eigen::Vector3d& origin_W, const Eigen::Vector3d& direction_W,
                 double max_range_m, std::vector<VoxelKey>* visited) {
  const double norm = direction_W.norm();
  if (!(norm > 0.0) || !origin_W.allFinite() || !direction_W.allFinite() || map_W.empty()) return -1;
  const Eigen::Vector3d d = direction_W / norm;
  const double voxel = map_W.voxel_m();
  // No voxel lies outside the map's extent: the walk is clipped to it, so its
  // steps are bounded by the extent, whatever the range or the origin.
  const Eigen::Vector3d lo = map_W.min_key().cast<double>() * voxel;
  const Eigen::Vector3d hi = (map_W.max_key().cast<double>() + Eigen::Vector3d::Ones()) * voxel;
  double t_enter = 0.0, t_exit = max_range_m;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (origin_W[a] < lo[a] || origin_W[a] >= hi[a]) return -1;
      continue;
    }
    const double t0 = (lo[a] - origin_W[a]) / d[a], t1 = (hi[a] - origin_W[a]) / d[a];
    t_enter = std::max(t_enter, std::min(t0, t1));
    t_exit = std::min(t_exit, std::max(t0, t1));
  }
  if (!(t_enter <= t_exit)) return -1;
  const Eigen::Vector3d start_W = origin_W + t_enter * d;
  VoxelKey key;
  for (int a = 0; a < 3; ++a) {
    const double k = std::floor(start_W[a] / voxel);
    key[a] = static_cast<int>(std::clamp(k, double(map_W.min_key()[a]), double(map_W.max_key()[a])));
  }
  // Amanatides & Woo: t_max = ray length at which the next boundary on each
  // axis is crossed, t_delta = ray length per voxel on that axis.
  Eigen::Vector3i step;
  Eigen::Vector3d t_max, t_delta;
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 0) {
      step[a] = 1;
      t_max[a] = ((key[a] + 1) * voxel - origin_W[a]) / d[a];
      t_delta[a] = voxel / d[a];
    } else if (d[a] < 0) {
      step[a] = -1;
      t_max[a] = (key[a] * voxel - origin_W[a]) / d[a];
      t_delta[a] = -voxel / d[a];
    } else {
      step[a] = 0;
      t_max[a] = t_delta[a] = std::numeric_limits<double>::infinity();
    }
  }
  const int64_t max_steps = (map_W.max_key() - map_W.min_key()).cast<int64_t>().sum() + 4;
  for (int64_t n = 0; n < max_steps; ++n) {
    if (visited) visited->push_back(key);
    const int64_t index = map_W.Find(key);
    if (index >= 0) return index;
    int axis = 0;
    if (t_max[1] < t_max[axis]) axis = 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    if (t_max[axis] > t_exit) return -1;
    key[axis] += step[axis];
    t_max[axis] += t_delta[axis];
  }
  return -1;
}

std::vector<Eigen::Vector2d> BeamPixels(const BoxDetection& box, int beams, double box_shrink) {
  std::vector<Eigen::Vector2d> pixels;
  if (beams <= 1) {
    pixels.emplace_back(0.5 * (box.x_min + box.x_max), 0.5 * (box.y_min + box.y_max));
    return pixels;
  }
  const double w = box.x_max - box.x_min, h = box.y_max - box.y_min;
  const double x0 = box.x_min + box_shrink * w, y0 = box.y_min + box_shrink * h;
  const double cw = (1.0 - 2.0 * box_shrink) * w / beams, ch = (1.0 - 2.0 * box_shrink) * h / beams;
  for (int j = 0; j < beams; ++j)
    for (int i = 0; i < beams; ++i) pixels.emplace_back(x0 + (i + 0.5) * cw, y0 + (j + 0.5) * ch);
  return pixels;
}

}  // namespace semap
