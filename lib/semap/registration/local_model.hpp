// The local model that frames register against (frame-to-model tracking): a
// sparse voxel map in the world frame W of the surfaces seen in the last
// `window_frames` frames. Each voxel keeps the running mean of its points and
// normals (weight capped so the model follows the latest views) and the last
// frame that saw it. Voxels whose normals disagree (edges, corners) are
// left out of rendering and export. It can be rendered into a camera view (z-buffered
// splats) for projective association, or exported as a cloud for search.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "semap/io/camera.hpp"
#include "semap/registration/point_map.hpp"

namespace semap {

class LocalModel {
 public:
  /// voxel_m > 0 [m], window_frames >= 1, max_weight >= 1 (points per voxel
  /// after which older observations are down-weighted). Throws UsageError.
  LocalModel(double voxel_m, int window_frames, int max_weight = 32);

  double voxel_m() const { return voxel_m_; }
  /// Voxels stored (active or not yet pruned).
  size_t size() const { return count_.size(); }
  /// Voxels seen within the window before `frame`.
  size_t ActiveSize(int frame) const;

  /// Adds the valid pixels of a point map seen at `frame`, placed in W by
  /// T_W_M (the map's frame M to W; identity when the map is in W); every
  /// `stride`-th pixel in u and v.
  void Insert(const PointMap& map_M, const Eigen::Isometry3d& T_W_M, int frame, int stride = 1);

  /// Forgets voxels last seen before frame - window_frames.
  void Prune(int frame);

  /// Renders the active voxels into the view T_W_V with `intrinsics`: level 0
  /// at that resolution, `levels` levels (each halves the previous). Points
  /// and normals of the result are in W. Back-facing voxels are skipped.
  PointPyramid Render(const Eigen::Isometry3d& T_W_V, const Intrinsics& intrinsics, int levels,
                      int frame) const;

  /// Active voxels' mean points and unit normals in W.
  void Export(int frame, std::vector<Eigen::Vector3f>& points_W,
              std::vector<Eigen::Vector3f>& normals_W) const;

  /// The active planar voxels' surfaces sampled at random (seeded,
  /// stratified): each voxel's plane (its mean point and normal) within the
  /// voxel's cube, about one point per spacing_m^2 [m]. A dense sampling tied
  /// neither to a camera's pixel grid nor to the voxel grid.
  void SampleSurfaces(int frame, double spacing_m, uint32_t seed, std::vector<Eigen::Vector3f>& points_W) const;

 private:
  bool Active(uint32_t index, int frame) const { return last_seen_[index] >= frame - window_; }
  /// |mean of the voxel's unit normals| >= kMinNormalAgreement.
  bool Planar(uint32_t index) const;
  /// An active, planar voxel's mean point and unit normal; false for any other.
  bool Surface(uint32_t index, int frame, Eigen::Vector3f& mean_W, Eigen::Vector3f& normal_W) const;
  static constexpr float kMinNormalAgreement = 0.9f;
  uint32_t FindOrAdd(uint64_t key);
  void Rehash(size_t slots);

  double voxel_m_;
  float inv_voxel_;
  int window_;
  float max_weight_;
  // Open addressing (linear probing): packed key -> voxel index.
  std::vector<uint64_t> slot_key_;
  std::vector<uint32_t> slot_index_;
  std::vector<uint64_t> key_;
  std::vector<Eigen::Vector3f> sum_point_;
  std::vector<Eigen::Vector3f> sum_normal_;
  std::vector<float> count_;
  std::vector<int> last_seen_;
};

}  // namespace semap
