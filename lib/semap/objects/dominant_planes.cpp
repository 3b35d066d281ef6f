#include "semap/objects/dominant_planes.hpp"

#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_plane.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <string>

#include "semap/base/async_stage.hpp"
#include "semap/base/error.hpp"
#include "semap/objects/voxel_components.hpp"

namespace semap {

namespace {

// The k1-th and k2-th smallest of `values` (k1 <= k2), the values
// std::nth_element would put there: a histogram finds the bins that hold
// them, and only those bins' values are ordered (a plane's piece has
// hundreds of thousands of voxels; ordering them all took most of the time).
std::pair<float, float> TwoRanks(const std::vector<float>& values, size_t k1, size_t k2) {
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  if (!(*lo < *hi)) return {*lo, *lo};
  constexpr size_t kBins = 1024;
  const float low = *lo, scale = static_cast<float>(kBins) / (*hi - *lo);
  // Monotone in v: a larger value never falls in a lower bin.
  const auto bin = [&](float v) { return std::min(kBins - 1, static_cast<size_t>((v - low) * scale)); };
  std::vector<size_t> count(kBins, 0);
  for (const float v : values) ++count[bin(v)];
  const auto find = [&](size_t k, size_t* rank_in_bin) {
    size_t b = 0;
    for (; k >= count[b]; ++b) k -= count[b];
    *rank_in_bin = k;
    return b;
  };
  size_t r1 = 0, r2 = 0;
  const size_t b1 = find(k1, &r1), b2 = find(k2, &r2);
  std::vector<float> in1, in2;
  for (const float v : values) {
    const size_t b = bin(v);
    if (b == b1) in1.push_back(v);
    if (b == b2) in2.push_back(v);
  }
  std::nth_element(in1.begin(), in1.begin() + static_cast<std::ptrdiff_t>(r1), in1.end());
  std::nth_element(in2.begin(), in2.begin() + static_cast<std::ptrdiff_t>(r2), in2.end());
  return {in1[r1], in2[r2]};
}

// The extent of points along the two principal axes of a plane piece: the
// 2nd to 98th percentile of the projections, so stray voxels do not count.
Eigen::Vector2f InPlaneExtent(const std::vector<Eigen::Vector3f>& points) {
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<float>(points.size());
  Eigen::Matrix3f covariance = Eigen::Matrix3f::Zero();
  for (const auto& p : points) covariance += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eigen(covariance);
  Eigen::Vector2f extent;
  std::vector<float> along(points.size());
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector3f direction = eigen.eigenvectors().col(2 - axis);  // the two largest
    for (size_t i = 0; i < points.size(); ++i) along[i] = (points[i] - mean).dot(direction);
    const auto [a, b] = TwoRanks(along, along.size() / 50, along.size() - 1 - along.size() / 50);
    extent[axis] = b - a;
  }
  return extent;
}

}  // namespace

void Validate(const PlaneConfig& c) {
  if (!(c.distance_m > 0 && c.distance_m < 1)) throw UsageError("--plane-distance", "must be in (0, 1) m");
  if (!(c.min_extent_m > 0)) throw UsageError("--plane-extent", "must be > 0 m");
  if (c.max_planes < 0 || c.max_planes > 1000) throw UsageError("--max-planes", "must be in [0, 1000]");
  if (c.sample_voxels < 100) throw UsageError("plane sample voxels", "must be at least 100");
  if (c.ransac_iterations < 1) throw UsageError("plane RANSAC iterations", "must be at least 1");
  if (!(c.min_share > 0 && c.min_share < 1)) throw UsageError("plane min share", "must be in (0, 1)");
  if (c.cell_voxels < 1 || c.cell_voxels > 100) throw UsageError("plane cell voxels", "must be in [1, 100]");
}

namespace {

/// One RANSAC round on the sample: the plane, and whether its sample
/// inliers span min_extent_m both ways (else no piece of it can, and the
/// map's voxels need no look).
struct RansacPlane {
  Eigen::Vector4f plane;  ///< n.x n.y n.z d, |n| = 1
  bool may_be_dominant = false;
};

// A plane of a map whose z is up, within kSnapDeg of a wall (vertical) or
// a floor (horizontal), made exactly one, when that keeps at least
// kSnapKeep of its sample inliers: RANSAC's planes through a noisy wall
// lean by a degree or two and cut it into slices, a map whose up is off by
// as much keeps its planes as found. The offset is the inliers' mean.
constexpr double kSnapDeg = 5.0;
constexpr double kSnapKeep = 0.95;

Eigen::Vector4f SnapToUp(pcl::SampleConsensusModelPlane<pcl::PointXYZ>& model,
                         const pcl::PointCloud<pcl::PointXYZ>& sample, const Eigen::Vector4f& plane,
                         double distance_m) {
  Eigen::Vector3f n = plane.head<3>().normalized();
  const double snap = std::sin(kSnapDeg * M_PI / 180.0);
  if (std::abs(n.z()) < snap) {
    n.z() = 0.0f;
  } else if (std::sqrt(n.x() * n.x() + n.y() * n.y()) < snap) {
    n = Eigen::Vector3f(0, 0, n.z() > 0 ? 1 : -1);
  } else {
    return plane;
  }
  n.normalize();
  pcl::Indices before;
  model.selectWithinDistance(plane, distance_m, before);
  Eigen::Vector4f snapped(n.x(), n.y(), n.z(), 0.0f);
  pcl::Indices inliers = before;
  for (int pass = 0; pass < 3 && !inliers.empty(); ++pass) {  // the offset, then the inliers again
    double sum = 0.0;
    for (const auto i : inliers) sum += n.dot(sample[i].getVector3fMap());
    snapped[3] = static_cast<float>(-sum / static_cast<double>(inliers.size()));
    model.selectWithinDistance(snapped, distance_m, inliers);
  }
  return inliers.size() >= kSnapKeep * static_cast<double>(before.size()) ? snapped : plane;
}

// How far each cell's voxels lie from its centre, at most [m]: a plane
// farther than distance_m + that from the centre has no voxel of the cell
// near it.
std::vector<float> CellRadii(const VoxelMap& map, const VoxelCells& cells,
                             const std::vector<Eigen::Vector3f>& position, std::vector<Eigen::Vector3f>* center_W) {
  const float cell_m = static_cast<float>(cells.cell_voxels * map.voxel_m());
  std::vector<float> radius(cells.count(), 0.0f);
  center_W->resize(cells.count());
  for (size_t c = 0; c < cells.count(); ++c) {
    (*center_W)[c] = (cells.cells.col(static_cast<Eigen::Index>(c)).cast<float>().array() + 0.5f) * cell_m;
  }
  for (uint32_t i = 0; i < map.size(); ++i) {  // in voxel order: the positions are read once, in order
    const uint32_t c = cells.cell_of[i];
    radius[c] = std::max(radius[c], (position[i] - (*center_W)[c]).norm());
  }
  return radius;
}

DominantPlanes FindOnMap(const VoxelMap& map, const VoxelCells& cells, const PlaneConfig& config) {
  DominantPlanes out;
  out.plane_of.assign(map.size(), -1);
  if (map.empty() || config.max_planes == 0) return out;
  // An even sample of the voxels (every step-th), on which RANSAC finds the
  // planes one after another, each round among the points no earlier round
  // took. The rounds need only the sample, so they run on a thread of their
  // own, a plane or more ahead of the look at the map's voxels near it.
  const size_t step = std::max<size_t>(1, map.size() / config.sample_voxels);
  pcl::PointCloud<pcl::PointXYZ>::Ptr sample(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<Eigen::Vector3f> heights_sample;
  for (size_t i = 0; i < map.size(); i += step) {
    const Eigen::Vector3f p = map.Position(static_cast<uint32_t>(i));
    sample->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    heights_sample.push_back(p);
  }
  out.distance_m = static_cast<float>(config.distance_m);
  if (config.z_up) out.floor_z_m = FindFloorHeight(heights_sample, out.distance_m);
  const size_t min_inliers = std::max<size_t>(3, static_cast<size_t>(config.min_share * sample->size()));
  AsyncStage<RansacPlane> rounds([&, round = 0]() mutable -> std::optional<RansacPlane> {
    if (round++ == config.max_planes || sample->size() < min_inliers) return std::nullopt;
    // One round as pcl::SACSegmentation (SACMODEL_PLANE, SAC_RANSAC,
    // optimized coefficients) does it, without linking pcl_segmentation and
    // pcl_features (about 40 ms of dynamic linking at every start): a fresh
    // plane model and RANSAC, the coefficients refined on the inliers by
    // least squares, the inliers selected again with them. PCL seeds the
    // model's generator with 12345: the same planes every run.
    pcl::Indices all(sample->size());
    std::iota(all.begin(), all.end(), 0);
    const pcl::SampleConsensusModelPlane<pcl::PointXYZ>::Ptr model(
        new pcl::SampleConsensusModelPlane<pcl::PointXYZ>(sample, all, false));
    pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, config.distance_m);
    ransac.setMaxIterations(config.ransac_iterations);
    if (!ransac.computeModel(0)) return std::nullopt;
    pcl::Indices inliers;
    ransac.getInliers(inliers);
    Eigen::VectorXf coefficients(4), refined(4);
    ransac.getModelCoefficients(coefficients);
    model->optimizeModelCoefficients(inliers, coefficients, refined);
    if (config.z_up) refined = SnapToUp(*model, *sample, refined, config.distance_m);
    model->selectWithinDistance(refined, config.distance_m, inliers);
    if (inliers.size() < min_inliers) return std::nullopt;
    RansacPlane found;
    found.plane = refined.head<4>();
    found.plane /= found.plane.head<3>().norm();
    std::vector<Eigen::Vector3f> sample_inliers;
    for (const auto i : inliers) sample_inliers.push_back((*sample)[i].getVector3fMap());
    found.may_be_dominant = InPlaneExtent(sample_inliers).minCoeff() >= static_cast<float>(config.min_extent_m);
    // The next round looks among the sample's other points.
    pcl::PointCloud<pcl::PointXYZ>::Ptr rest(new pcl::PointCloud<pcl::PointXYZ>);
    std::vector<uint8_t> taken(sample->size(), 0);
    for (const auto i : inliers) taken[i] = 1;
    for (size_t i = 0; i < sample->size(); ++i) {
      if (!taken[i]) rest->push_back((*sample)[i]);
    }
    sample = rest;
    return found;
  }, 2);
  // Every voxel's position once (12 bytes each, read by every round).
  std::vector<Eigen::Vector3f> position(map.size());
  for (uint32_t i = 0; i < map.size(); ++i) position[i] = map.Position(i);
  std::vector<Eigen::Vector3f> center_W;
  const std::vector<float> radius = CellRadii(map, cells, position, &center_W);
  std::vector<uint64_t> candidate(map.size() / 64 + 1, 0);  // a bit per voxel: the scan stays in cache
  const float distance = static_cast<float>(config.distance_m);
  constexpr float kMargin = 1e-3f;  // [m], far above the floats' rounding
  while (const std::optional<RansacPlane> round = rounds.Next()) {
    const Eigen::Vector4f& plane = round->plane;
    // The map's voxels near it that no earlier plane took, in pieces: the
    // voxels of the cells it passes near, each then tested on its own.
    std::vector<uint32_t> near;
    if (round->may_be_dominant) {
      for (size_t c = 0; c < cells.count(); ++c) {
        if (std::abs(plane.head<3>().dot(center_W[c]) + plane[3]) > distance + radius[c] + kMargin) continue;
        for (uint32_t j = cells.voxel_begin[c]; j < cells.voxel_begin[c + 1]; ++j) {
          candidate[cells.voxels[j] >> 6] |= uint64_t{1} << (cells.voxels[j] & 63);
        }
      }
      for (size_t w = 0; w < candidate.size(); ++w) {  // in voxel order
        for (; candidate[w]; candidate[w] &= candidate[w] - 1) {
          const auto i = static_cast<uint32_t>(64 * w + __builtin_ctzll(candidate[w]));
          if (out.plane_of[i] < 0 && std::abs(plane.head<3>().dot(position[i]) + plane[3]) <= distance) {
            near.push_back(i);
          }
        }
      }
    }
    const VoxelComponents pieces = ConnectedComponents(cells, near);
    // A piece of min_extent_m x min_extent_m holds at least a tenth of the
    // voxels that would fill it: smaller ones are not measured.
    const double side_voxels = config.min_extent_m / map.voxel_m();
    const size_t min_voxels = static_cast<size_t>(0.1 * side_voxels * side_voxels);
    std::vector<std::vector<Eigen::Vector3f>> points(pieces.count());
    for (size_t c = 0; c < pieces.count(); ++c) {
      if (pieces.sizes[c] >= min_voxels) points[c].reserve(pieces.sizes[c]);
    }
    for (size_t k = 0; k < near.size(); ++k) {
      const int c = pieces.component_of[k];
      if (pieces.sizes[c] >= min_voxels) points[c].push_back(position[near[k]]);
    }
    std::vector<uint8_t> dominant(pieces.count(), 0);
    for (size_t c = 0; c < pieces.count(); ++c) {
      if (points[c].size() < std::max<size_t>(3, min_voxels)) continue;
      const Eigen::Vector2f extent = InPlaneExtent(points[c]);
      dominant[c] = extent.minCoeff() >= static_cast<float>(config.min_extent_m);
    }
    // A wall's pieces that the objects in front of it part from its
    // dominant ones (the wall under a table, between two cabinets) are the
    // wall too. Only walls: desk tops of one height are no floor or ceiling
    // because a group of them spans min_extent_m.
    if (config.z_up && !IsHorizontal(plane) &&
        std::find(dominant.begin(), dominant.end(), 1) != dominant.end()) {
      std::fill(dominant.begin(), dominant.end(), 1);
    }
    DominantPlane found{plane, 0};
    const auto index = static_cast<int16_t>(out.planes.size());
    for (size_t k = 0; k < near.size(); ++k) {
      if (dominant[pieces.component_of[k]]) out.plane_of[near[k]] = index, ++found.voxels;
    }
    if (found.voxels > 0) {
      out.planes.push_back(found);
      out.voxels_on_planes += found.voxels;
    }
  }
  return out;
}

}  // namespace

float FindFloorHeight(const std::vector<Eigen::Vector3f>& points_W, float distance_m) {
  constexpr double kFloorShare = 0.03, kBelowShare = 0.02;  // [-] (DominantPlanes::floor_z_m)
  constexpr float kBelowM = 0.1f;                           // [m]
  constexpr float kNone = std::numeric_limits<float>::quiet_NaN();
  if (points_W.empty() || !(distance_m > 0)) return kNone;
  // Heights in bins of distance_m, from the lowest point up to 3 m above it
  // (a floor lies below the rest of the room), bin 0 empty: a level within
  // distance_m spans up to three bins.
  float lowest = std::numeric_limits<float>::infinity();
  for (const Eigen::Vector3f& p : points_W) lowest = std::min(lowest, p.z());
  const int bins = static_cast<int>(std::ceil(3.0f / distance_m)) + 3;
  std::vector<size_t> count(static_cast<size_t>(bins), 0);
  for (const Eigen::Vector3f& p : points_W) {
    const float b = 1.0f + (p.z() - lowest) / distance_m;
    if (b < static_cast<float>(bins)) ++count[static_cast<size_t>(b)];
  }
  const double n = static_cast<double>(points_W.size());
  const int gap = static_cast<int>(std::ceil(kBelowM / distance_m));  // bins of kBelowM
  size_t below = 0;  // points in the bins at least kBelowM under bin b
  for (int b = 1; b + 1 < bins; ++b) {
    below += b - gap >= 0 ? count[static_cast<size_t>(b - gap)] : 0;
    if (static_cast<double>(below) > kBelowShare * n) break;
    const size_t level = count[b - 1] + count[b] + count[b + 1];
    if (static_cast<double>(level) < kFloorShare * n || count[b] < std::max(count[b - 1], count[b + 1])) continue;
    // The mean height of the points within distance_m of the bin's centre.
    const float centre = lowest + (static_cast<float>(b) - 0.5f) * distance_m;
    double sum = 0.0;
    size_t on = 0;
    for (const Eigen::Vector3f& p : points_W) {
      if (std::abs(p.z() - centre) <= distance_m) sum += p.z(), ++on;
    }
    return on ? static_cast<float>(sum / static_cast<double>(on)) : kNone;
  }
  return kNone;
}

bool IsHorizontal(const Eigen::Vector4f& plane) {
  return std::abs(plane.z()) > std::cos(30.0 * M_PI / 180.0);
}

bool NearFloor(const DominantPlanes& planes, const Eigen::Vector3f& p_W) {
  return p_W.z() - planes.floor_z_m <= planes.distance_m;  // false for NaN: no floor
}

DominantPlanes FindDominantPlanes(const VoxelMap& map, const PlaneConfig& config) {
  Validate(config);
  return FindOnMap(map, FindVoxelCells(map, config.cell_voxels), config);
}

DominantPlanes FindDominantPlanes(const VoxelMap& map, const VoxelCells& cells, const PlaneConfig& config) {
  Validate(config);
  if (cells.cell_voxels != config.cell_voxels || cells.cell_of.size() != map.size()) {
    throw Error("FindDominantPlanes: the cells are not the map's cells of " + std::to_string(config.cell_voxels) +
                " voxels");
  }
  return FindOnMap(map, cells, config);
}

}  // namespace semap
