#include "semap/objects/object_geometry.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace semap {

namespace {

// Each voxel's weight in its object's centroid, 1 / (the object's voxels
// in the 3^3 cells of kSurfaceCellVoxels^3 voxels around its cell, a 6 cm
// cube at 1 cm): depth noise spreads a surface over several voxels, more
// the farther it was seen, so the plain mean leans towards the surfaces seen
// from afar; with these weights each patch of surface counts by its area.
// Box sums over a dense grid of the cells of the voxels' bounding box, one
// axis after another; a box of more than kMaxDenseCells cells keeps the
// plain mean (all weights 1).
constexpr int kSurfaceCellVoxels = 2;
constexpr size_t kMaxDenseCells = size_t{1} << 24;

std::vector<float> SurfaceWeights(const VoxelMap& map, const std::vector<Eigen::Vector3f>& position) {
  std::vector<float> weight(position.size(), 1.0f);
  std::vector<VoxelKey> cells(position.size());
  VoxelKey lo = VoxelKey::Constant(std::numeric_limits<int>::max()), hi = -lo;
  for (size_t i = 0; i < position.size(); ++i) {
    const VoxelKey k = map.KeyOf(position[i]);
    for (int a = 0; a < 3; ++a) cells[i][a] = static_cast<int>(std::floor(k[a] / double{kSurfaceCellVoxels}));
    lo = lo.cwiseMin(cells[i]), hi = hi.cwiseMax(cells[i]);
  }
  const Eigen::Array3i size = (hi - lo).array() + 1;
  if (position.empty() || (size.cast<double>().prod() > static_cast<double>(kMaxDenseCells))) return weight;
  auto index = [&](const VoxelKey& c) {
    const VoxelKey d = c - lo;
    return (static_cast<size_t>(d.z()) * size.y() + d.y()) * size.x() + d.x();
  };
  std::vector<uint8_t> count(static_cast<size_t>(size.prod()), 0);  // at most 8 x 3^3 = 216
  for (const VoxelKey& c : cells) ++count[index(c)];
  // The sum over 3 cells along each axis in turn, in place with a copy of the line.
  const size_t stride[3] = {1, static_cast<size_t>(size.x()), static_cast<size_t>(size.x()) * size.y()};
  std::vector<uint8_t> line;
  for (int axis = 0; axis < 3; ++axis) {
    const int n = size[axis], a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    line.resize(n);
    for (int i2 = 0; i2 < size[a2]; ++i2) {
      for (int i1 = 0; i1 < size[a1]; ++i1) {
        uint8_t* first = &count[i1 * stride[a1] + i2 * stride[a2]];
        for (int j = 0; j < n; ++j) line[j] = first[j * stride[axis]];
        for (int j = 0; j < n; ++j) {
          const int sum = line[j] + (j > 0 ? line[j - 1] : 0) + (j + 1 < n ? line[j + 1] : 0);
          first[j * stride[axis]] = static_cast<uint8_t>(sum);
        }
      }
    }
  }
  for (size_t i = 0; i < cells.size(); ++i) weight[i] = 1.0f / static_cast<float>(count[index(cells[i])]);
  return weight;
}

}  // namespace

void SetGeometry(const VoxelMap& map, MapObject& o, uint32_t centroid_min_samples) {
  std::vector<Eigen::Vector3f> position(o.voxels.size());  // read from the map once, used four times
  for (size_t i = 0; i < o.voxels.size(); ++i) position[i] = map.Position(o.voxels[i]);
  std::vector<Eigen::Vector3f> surface;
  for (size_t i = 0; centroid_min_samples > 0 && i < o.voxels.size(); ++i) {
    if (map.Count(o.voxels[i]) >= centroid_min_samples) surface.push_back(position[i]);
  }
  constexpr size_t kMinSurfaceVoxels = 10;
  if (surface.size() < kMinSurfaceVoxels) surface = position;
  const std::vector<float> weight = SurfaceWeights(map, surface);
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  double weights = 0;
  for (size_t i = 0; i < surface.size(); ++i) {
    weighted += weight[i] * surface[i].cast<double>();
    weights += weight[i];
  }
  o.centroid_W = (weighted / weights).cast<float>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  o.aabb_min_W = o.aabb_max_W = position.front();
  for (const Eigen::Vector3f& p : position) {
    sum += p.cast<double>();
    o.aabb_min_W = o.aabb_min_W.cwiseMin(p);
    o.aabb_max_W = o.aabb_max_W.cwiseMax(p);
  }
  const Eigen::Vector3d mean = sum / static_cast<double>(o.voxels.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3f& p : position) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    covariance += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
  Eigen::Matrix3f R = eigen.eigenvectors().rowwise().reverse().cast<float>();  // largest axis first
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  const Eigen::Vector3f mean_f = mean.cast<float>();
  for (const Eigen::Vector3f& p : position) {
    const Eigen::Vector3f q = R.transpose() * (p - mean_f);
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  o.obb.R_W_B = R.cast<double>();
  o.obb.extents_m = (hi - lo).cast<double>();
  o.obb.center_W = (mean_f + R * (0.5f * (lo + hi))).cast<double>();
}

}  // namespace semap
