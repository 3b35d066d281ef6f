#include "semap/registration/pcl_icp.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <Eigen/Eigenvalues>
#include <cmath>

namespace semap {

namespace {

// ---------------------------------------------------------------- PCL path

// Exposes the iteration count PCL keeps protected.
template <class Base>
class WithIterations : public Base {
 public:
  int Iterations() const { return this->nr_iterations_; }
};

// Scales the rotation block by the mean range so lambda_min/lambda_max is
// dimensionless (same measure as AlignProjective).
double Conditioning(const Eigen::Matrix<double, 6, 6>& JtJ, double mean_range_m) {
  Eigen::Matrix<double, 6, 1> s;
  const double L = std::max(mean_range_m, 1e-3);
  s << 1 / L, 1 / L, 1 / L, 1, 1, 1;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> solver(s.asDiagonal() * JtJ * s.asDiagonal(),
                                                                    Eigen::EigenvaluesOnly);
  const auto& ev = solver.eigenvalues();
  return ev(5) > 0 ? std::max(0.0, ev(0)) / ev(5) : 0.0;
}

// Figures of a PCL result, one definition for all PCL methods: nearest model
// point within max_correspondence_m is an inlier; RMSE and conditioning are
// point-to-plane with the model normal.
void Score(const pcl::PointCloud<pcl::PointNormal>& source_C, const pcl::PointCloud<pcl::PointNormal>& target_W,
           const pcl::KdTreeFLANN<pcl::PointNormal>& tree, double max_correspondence_m, PclIcpResult& out) {
  const Eigen::Isometry3f T = out.T_W_C.cast<float>();
  const Eigen::Vector3d c = out.T_W_C.translation();
  Eigen::Matrix<double, 6, 6> JtJ = Eigen::Matrix<double, 6, 6>::Zero();
  std::vector<int> index(1);
  std::vector<float> sq_dist(1);  // KdTreeFLANN returns squared distances
  const float max_sq = static_cast<float>(max_correspondence_m * max_correspondence_m);
  int inliers = 0;
  double sum_r2 = 0, sum_range = 0;
  for (const auto& s : source_C.points) {
    pcl::PointNormal p;
    p.getVector3fMap() = T * s.getVector3fMap();
    if (tree.nearestKSearch(p, 1, index, sq_dist) < 1 || sq_dist[0] > max_sq) continue;
    const auto& q = target_W.points[index[0]];
    const Eigen::Vector3d n = q.getNormalVector3fMap().cast<double>();
    const Eigen::Vector3d pw = p.getVector3fMap().cast<double>();
    const double r = n.dot(pw - q.getVector3fMap().cast<double>());
    Eigen::Matrix<double, 6, 1> J;
    J << (pw - c).cross(n), n;
    JtJ += J * J.transpose();
    sum_r2 += r * r;
    sum_range += (pw - c).norm();
    ++inliers;
  }
  out.inlier_ratio = source_C.empty() ? 0.0 : static_cast<double>(inliers) / source_C.size();
  out.rmse_m = inliers > 0 ? std::sqrt(sum_r2 / inliers) : 0.0;
  out.conditioning = inliers >= 6 ? Conditioning(JtJ, sum_range / inliers) : 0.0;
}

template <class Icp>
void RunPcl(Icp& icp, const Eigen::Isometry3d& init_T_W_C, const RegistrationConfig& config, PclIcpResult& out) {
  icp.setMaxCorrespondenceDistance(config.max_correspondence_m);
  icp.setMaximumIterations(config.pcl_max_iterations);
  icp.setTransformationEpsilon(1e-10);
  icp.setEuclideanFitnessEpsilon(1e-10);
  // PCL's default also stops when the MSE changes by < 1e-5 relative, which
  // ends point-to-plane ICP after a few steps, millimetres short.
  icp.getConvergeCriteria()->setRelativeMSE(1e-12);
  typename Icp::PointCloudSource aligned;
  icp.align(aligned, init_T_W_C.matrix().cast<float>());
  out.converged = icp.hasConverged();
  out.iterations = icp.Iterations();
  out.T_W_C.matrix() = icp.getFinalTransformation().template cast<double>();
  out.T_W_C.linear() = Eigen::Quaterniond(out.T_W_C.rotation()).normalized().toRotationMatrix();
}

// Point-to-point ICP pairs each source point with its nearest target point,
// so every gap in the target and every source point without a counterpart
// pulls the result: 41 mm on the two-frame test with plain voxel clouds. Its
// source is therefore the frame's interior only, its target a dense random
// sampling of the model's surfaces, and its model is fed at twice the
// resolution (see AlignPcl and Tracker::State::Integrate for the figures).
constexpr int kInteriorBorderDivisor = 16;  // border margin: 1/16 of the image width and height
constexpr int kInteriorRadiusPx = 2;        // neighbourhood that must be valid and smooth [px]
constexpr float kInteriorMaxNormalDeg = 20;  // a larger normal change in it is a crease [deg]
constexpr double kTargetSpacingPerVoxel = 6;  // target sampling spacing = voxel / 6

// Pixel i lies away from the image border, from depth edges and holes, and
// from creases: a neighbour of a point like it is likely seen in the model.
bool Interior(const PointMap& map, int i, int border_u, int border_v, float min_normal_dot) {
  const int w = map.width, h = map.height, u = i % w, v = i / w;
  if (u < border_u || v < border_v || u >= w - border_u || v >= h - border_v) return false;
  const Eigen::Vector3f& n = map.normals[i];
  for (int dv = -kInteriorRadiusPx; dv <= kInteriorRadiusPx; ++dv) {
    for (int du = -kInteriorRadiusPx; du <= kInteriorRadiusPx; ++du) {
      const int uu = u + du, vv = v + dv;
      if (uu < 0 || vv < 0 || uu >= w || vv >= h) return false;
      if (!map.Valid(vv * w + uu) || map.normals[vv * w + uu].dot(n) < min_normal_dot) return false;
    }
  }
  return true;
}

}  // namespace

PclIcpResult AlignPcl(IcpMethod method, const PointMap& source_level_C, const LocalModel& model, int frame,
                        const Eigen::Isometry3d& init_T_W_C, const RegistrationConfig& config) {
  PclIcpResult out;
  out.T_W_C = init_T_W_C;
  // Source: valid pixels (point-to-point: interior ones), downsampled to the
  // model voxel. Two-frame test, point-to-point: 0.50 mm with the interior
  // rule, 2.9 mm without, 2.0 mm without its border margin (the strip the
  // model has not seen yet). Without its crease test princeton-box ATE goes
  // from 0.86 to 1.36 cm.
  const bool interior_only = method == IcpMethod::kPointToPoint;
  const int border_u = source_level_C.width / kInteriorBorderDivisor;
  const int border_v = source_level_C.height / kInteriorBorderDivisor;
  const float min_normal_dot = std::cos(kInteriorMaxNormalDeg * static_cast<float>(M_PI) / 180.0f);
  auto raw = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  for (size_t i = 0; i < source_level_C.points.size(); ++i) {
    if (!source_level_C.Valid(static_cast<int>(i))) continue;
    if (interior_only && !Interior(source_level_C, static_cast<int>(i), border_u, border_v, min_normal_dot)) {
      continue;
    }
    pcl::PointNormal p;
    p.getVector3fMap() = source_level_C.points[i];
    p.getNormalVector3fMap() = source_level_C.normals[i];
    raw->push_back(p);
  }
  auto source = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  pcl::VoxelGrid<pcl::PointNormal> grid;
  const float leaf = static_cast<float>(config.voxel_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setInputCloud(raw);
  grid.filter(*source);
  for (auto& p : source->points) p.getNormalVector3fMap().normalize();

  auto target = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  std::vector<Eigen::Vector3f> points_W, normals_W;
  model.Export(frame, points_W, normals_W);
  for (size_t i = 0; i < points_W.size(); ++i) {
    pcl::PointNormal p;
    p.getVector3fMap() = points_W[i];
    p.getNormalVector3fMap() = normals_W[i];
    target->push_back(p);
  }
  if (source->size() < 10 || target->size() < 10) return out;

  if (method == IcpMethod::kPointToPlane) {
    WithIterations<pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal>> icp;
    // Reciprocal pairs: one-way nearest neighbours stop 1.6 mm short on the
    // two-frame test (0.3 mm with) and 1.2 cm ATE on princeton-box (0.4 cm
    // with), at twice the time.
    icp.setUseReciprocalCorrespondences(true);
    icp.setInputSource(source);
    icp.setInputTarget(target);
    RunPcl(icp, init_T_W_C, config, out);
  } else {
    auto source_xyz = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    auto target_xyz = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    pcl::copyPointCloud(*source, *source_xyz);
    if (method == IcpMethod::kGicp) {
      pcl::copyPointCloud(*target, *target_xyz);
      WithIterations<pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>> icp;
      icp.setInputSource(source_xyz);
      icp.setInputTarget(target_xyz);
      RunPcl(icp, init_T_W_C, config, out);
    } else {
      // Target: the model's surfaces sampled at random, much denser than the
      // source. Against the voxel means (a 2 cm lattice) the pairs stay
      // biased: 37 mm on the two-frame test and 1.65 cm princeton-box ATE
      // (0.50 mm and 0.86 cm sampled).
      std::vector<Eigen::Vector3f> dense_W;
      model.SampleSurfaces(frame, config.voxel_m / kTargetSpacingPerVoxel, static_cast<uint32_t>(frame), dense_W);
      target_xyz->reserve(dense_W.size());
      for (const auto& p : dense_W) target_xyz->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
      WithIterations<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>> icp;
      // Reciprocal pairs, as for point-to-plane: princeton-box ATE 1.08 ->
      // 0.86 cm, at 1.3x the time.
      icp.setUseReciprocalCorrespondences(true);
      icp.setInputSource(source_xyz);
      icp.setInputTarget(target_xyz);
      RunPcl(icp, init_T_W_C, config, out);
    }
  }
  if (!out.T_W_C.matrix().allFinite()) {
    out.T_W_C = init_T_W_C;
    out.converged = false;
    return out;
  }
  pcl::KdTreeFLANN<pcl::PointNormal> tree;
  tree.setInputCloud(target);
  Score(*source, *target, tree, config.max_correspondence_m, out);
  return out;
}

}  // namespace semap
