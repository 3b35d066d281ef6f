#include "semap/registration/tracker.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "semap/io/atomic_file.hpp"
#include "semap/base/error.hpp"
#include "semap/registration/local_model.hpp"
#include "semap/registration/projective_icp.hpp"
#include "semap/io/trajectory.hpp"

namespace semap {

namespace {

struct MethodName {
  IcpMethod method;
  const char* name;
};
constexpr MethodName kMethods[] = {{IcpMethod::kPointToPoint, "point-to-point"},
                                   {IcpMethod::kPointToPlane, "point-to-plane"},
                                   {IcpMethod::kGicp, "gicp"},
                                   {IcpMethod::kProjective, "projective"}};

}  // namespace

IcpMethod ParseIcpMethod(const std::string& name) {
  for (const auto& m : kMethods) {
    if (name == m.name) return m.method;
  }
  throw UsageError("--icp", "unknown method '" + name +
                                "' (expected point-to-point, point-to-plane, gicp or projective)");
}

const char* ToString(IcpMethod method) {
  for (const auto& m : kMethods) {
    if (m.method == method) return m.name;
  }
  return "unknown";
}

std::vector<std::string> IcpMethodNames() {
  std::vector<std::string> names;
  for (const auto& m : kMethods) names.push_back(m.name);
  return names;
}

void Validate(const RegistrationConfig& c) {
  const auto positive = [](double x) { return x > 0 && std::isfinite(x); };
  if (!positive(c.voxel_m)) throw UsageError("--icp-voxel", "must be > 0 m");
  if (c.max_iterations < 1 || c.max_iterations > 1000) throw UsageError("--icp-iterations", "must be in [1, 1000]");
  if (c.pcl_max_iterations < 1 || c.pcl_max_iterations > 1000) {
    throw UsageError("--pcl-iterations", "must be in [1, 1000]");
  }
  if (!positive(c.max_correspondence_m)) throw UsageError("--max-correspondence", "must be > 0 m");
  if (!(c.max_normal_angle_deg > 0 && c.max_normal_angle_deg <= 180)) {
    throw UsageError("--max-normal-angle", "must be in (0, 180] deg");
  }
  if (!positive(c.huber_m)) throw UsageError("--huber", "must be > 0 m");
  if (!(c.noise_exponent >= 0 && c.noise_exponent <= 4)) throw UsageError("--noise-exponent", "must be in [0, 4]");
  if (!(c.photometric_scale_m >= 0) || !std::isfinite(c.photometric_scale_m)) {
    throw UsageError("--photometric-scale", "must be >= 0 m");
  }
  if (c.finest_halvings < -1 || c.finest_halvings > 3) {
    throw UsageError("--icp-downsample", "must be in [0, 3], or -1 for automatic");
  }
  if (c.pyramid_levels < 1 || c.pyramid_levels > 5) throw UsageError("--pyramid-levels", "must be in [1, 5]");
  if (c.model_window_frames < 1) throw UsageError("--model-window", "must be at least 1 frame");
  if (!(c.min_depth_m >= 0) || !std::isfinite(c.min_depth_m)) throw UsageError("--icp-min-depth", "must be >= 0 m");
  if (!(c.max_depth_m > c.min_depth_m) || !std::isfinite(c.max_depth_m)) {
    throw UsageError("--icp-max-depth", "must be finite and greater than --icp-min-depth");
  }
  Validate(c.depth_filter);
  if (c.min_valid_pixels < 0) throw UsageError("--min-valid-pixels", "must be >= 0");
  if (!(c.min_inlier_ratio >= 0 && c.min_inlier_ratio <= 1)) throw UsageError("--min-inlier-ratio", "must be in [0, 1]");
  if (!positive(c.max_rmse_m)) throw UsageError("--max-rmse", "must be > 0 m");
  if (!(c.min_conditioning >= 0 && c.min_conditioning < 1)) throw UsageError("--min-conditioning", "must be in [0, 1)");
  if (!positive(c.max_prior_deviation_m)) throw UsageError("--max-prior-deviation", "must be > 0 m");
  if (!positive(c.max_prior_deviation_deg)) throw UsageError("--max-prior-deviation-deg", "must be > 0 deg");
  if (c.reseed_after_failures < 1) throw UsageError("--reseed-after-failures", "must be at least 1");
}

namespace {

// ---------------------------------------------------------------- PCL path

// Exposes the iteration count PCL keeps protected.
template <class Base>
class WithIterations : public Base {
 public:
  int Iterations() const { return this->nr_iterations_; }
};

struct CloudAlignment {
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  bool converged = false;
  int iterations = 0;
  double inlier_ratio = 0, rmse_m = 0, conditioning = 0;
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
           const pcl::KdTreeFLANN<pcl::PointNormal>& tree, double max_correspondence_m, CloudAlignment& out) {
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
void RunPcl(Icp& icp, const Eigen::Isometry3d& init_T_W_C, const RegistrationConfig& config, CloudAlignment& out) {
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

CloudAlignment AlignPcl(IcpMethod method, const PointMap& source_level_C, const LocalModel& model, int frame,
                        const Eigen::Isometry3d& init_T_W_C, const RegistrationConfig& config) {
  CloudAlignment out;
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

// ------------------------------------------------------------ motion prior

// Constant velocity: the last body-frame motion, scaled to the time step.
Eigen::Isometry3d PredictConstantVelocity(const std::vector<StampedPose>& history, double t) {
  if (history.empty()) return Eigen::Isometry3d::Identity();
  const StampedPose& last = history.back();
  if (history.size() < 2) return last.T_W_C;
  const StampedPose& before = history[history.size() - 2];
  const Eigen::Isometry3d delta = before.T_W_C.inverse() * last.T_W_C;
  const double dt_last = last.timestamp - before.timestamp;
  const double ratio = dt_last > 0 ? std::clamp((t - last.timestamp) / dt_last, 0.0, 3.0) : 1.0;
  const Eigen::AngleAxisd aa(delta.rotation());
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() = Eigen::AngleAxisd(aa.angle() * ratio, aa.axis()).toRotationMatrix();
  scaled.translation() = delta.translation() * ratio;
  return last.T_W_C * scaled;
}

std::string Describe(const char* what, double value, const char* op, double limit) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s %.4g %s %.4g", what, value, op, limit);
  return buf;
}

}  // namespace

// ------------------------------------------------------------------ Tracker

struct Tracker::State {
  Intrinsics intrinsics;
  Intrinsics finest;  // intrinsics of the finest pyramid level
  Intrinsics filtered_k;  // of the filtered depth: half resolution if the finest level is halved at all
  RegistrationConfig config;
  ProjectiveIcpConfig icp;
  LocalModel model;
  std::vector<StampedPose> history;  // last two poses (for the velocity)
  // The photometric term's reference: the last frame integrated into the
  // model, with its image (empty when frames have no colour).
  PhotometricReference reference;
  int frame = 0;
  int consecutive_failures = 0;
  int halvings = 0;  // finest_halvings, resolved for the image size

  State(const Intrinsics& k, const RegistrationConfig& c)
      : intrinsics(k), finest(k), filtered_k(k), config(c), model(c.voxel_m, c.model_window_frames) {
    halvings = c.finest_halvings;
    if (halvings < 0) {
      halvings = 0;
      while (halvings < 3 && (k.width >> (halvings + 1)) >= 160) ++halvings;
    }
    for (int i = 0; i < halvings; ++i) finest = HalvedIntrinsics(finest);
    if (halvings > 0) filtered_k = HalvedIntrinsics(k);
    icp.iterations = {c.max_iterations, std::max(1, (c.max_iterations + 1) / 2),
                      std::max(1, (c.max_iterations + 1) / 2 - 1)};
    icp.iterations.resize(static_cast<size_t>(c.pyramid_levels), icp.iterations.back());
    icp.max_correspondence_m = c.max_correspondence_m;
    icp.max_normal_angle_deg = c.max_normal_angle_deg;
    icp.huber_m = c.huber_m;
    icp.noise_exponent = c.noise_exponent;
    icp.photometric_scale_m = c.method == IcpMethod::kProjective ? c.photometric_scale_m : 0.0;
  }

  void Remember(double t, const Eigen::Isometry3d& T) {
    history.push_back({t, T});
    if (history.size() > 2) history.erase(history.begin());
  }

  // filtered_m: the filtered depth, of filtered_k (used by point-to-point
  // only). The frame becomes the photometric reference when it has an image.
  void Integrate(const PointPyramid& source_C, const cv::Mat& filtered_m, const Eigen::Isometry3d& T_W_C,
                 IntensityPyramid& intensity) {
    if (!intensity.empty()) {
      reference.intensity = std::move(intensity);
      reference.points_R = source_C;
      reference.T_W_R = T_W_C;
    }
    if (config.method == IcpMethod::kPointToPoint) {
      // Point-to-point samples its target from the model's voxel planes, which
      // needs voxels without gaps: at 160x120 a far ceiling is hit every 7 cm,
      // at 320x240 every 2-4 cm (two-frame test: 2.3 mm -> 0.50 mm).
      model.Insert(BuildPointPyramid(filtered_m, filtered_k, 1)[0], T_W_C, frame, 1);
      return;
    }
    // About 2 points per voxel and pixel row at 1 m are enough for the mean.
    const int stride = std::clamp(static_cast<int>(config.voxel_m * finest.fx / 2.5), 1, 4);
    model.Insert(source_C[0], T_W_C, frame, stride);
  }
};

Tracker::Tracker(const Intrinsics& intrinsics, const RegistrationConfig& config) {
  Validate(intrinsics);
  Validate(config);
  state_ = std::make_unique<State>(intrinsics, config);
}

Tracker::~Tracker() = default;

const RegistrationConfig& Tracker::config() const { return state_->config; }

size_t Tracker::ModelSize() const { return state_->model.ActiveSize(state_->frame); }

namespace {
// CPU time of the calling thread [ms]: stage times stay meaningful when other
// processes share the cores.
double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
double MsSince(double& since) {
  const double now = ThreadCpuMs();
  const double ms = now - since;
  since = now;
  return ms;
}
}  // namespace

FrameRegistration Tracker::Track(double timestamp, const cv::Mat& depth,
                                 const std::optional<Eigen::Isometry3d>& prior_T_W_C, const cv::Mat& color) {
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = ThreadCpuMs();
  double lap = cpu_start;
  State& s = *state_;
  const RegistrationConfig& c = s.config;
  if (!depth.empty() && (depth.type() != CV_16UC1 || depth.cols != s.intrinsics.width ||
                         depth.rows != s.intrinsics.height)) {
    throw Error("Tracker::Track: depth must be CV_16UC1 of " + std::to_string(s.intrinsics.width) + "x" +
                std::to_string(s.intrinsics.height));
  }
  if (!color.empty() && ((color.type() != CV_8UC3 && color.type() != CV_8UC1) || color.cols != s.intrinsics.width ||
                         color.rows != s.intrinsics.height)) {
    throw Error("Tracker::Track: color must be CV_8UC3 or CV_8UC1 of " + std::to_string(s.intrinsics.width) + "x" +
                std::to_string(s.intrinsics.height));
  }
  FrameRegistration row;
  row.timestamp = timestamp;
  const bool first = s.history.empty();

  // 1. Depth in metres, halved to the finest pyramid level, filtered (at
  // half resolution, or at full if there is no halving: `filtered`).
  const cv::Mat depth_m = DepthToMetres(depth, s.intrinsics.depth_scale, c.min_depth_m, c.max_depth_m);
  cv::Mat filtered;
  row.valid_depth_pixels = CountValidDepth(depth_m);
  // The filter runs at half resolution (at most): on coarser images its
  // window spans so much of a slanted surface that the curvature of z(u, v)
  // biases the mean (1 mm on the synthetic pair at 160x120).
  cv::Mat half = depth_m;
  for (int i = 0; i < s.halvings; ++i) {
    half = HalveDepth(half, c.depth_filter.sigma_depth_m);
    if (i == 0 && c.filter_depth && !half.empty()) half = FilterDepth(half, c.depth_filter);
    if (i == 0) filtered = half;
  }
  if (s.halvings == 0 && c.filter_depth && !half.empty()) half = FilterDepth(half, c.depth_filter);
  if (s.halvings == 0) filtered = half;

  // 2. Motion prior.
  const Eigen::Isometry3d T_prior =
      first ? c.initial_T_W_C.value_or(prior_T_W_C.value_or(Eigen::Isometry3d::Identity()))
            : prior_T_W_C.value_or(PredictConstantVelocity(s.history, timestamp));
  row.T_W_C = T_prior;

  PointPyramid source_C;
  if (row.valid_depth_pixels < c.min_valid_pixels) {
    row.failure = Describe("valid depth pixels", row.valid_depth_pixels, "<", c.min_valid_pixels);
  } else {
    source_C = BuildPointPyramid(half, s.finest, c.pyramid_levels);
  }
  IntensityPyramid intensity;
  if (s.icp.photometric_scale_m > 0 && !source_C.empty()) {
    intensity = BuildIntensityPyramid(color, s.halvings, c.pyramid_levels);
  }
  row.preprocess_ms = MsSince(lap);

  // No model yet (first frame, or only frames without depth so far): this
  // frame's pose is the prior and it seeds the model.
  const bool seed = s.model.ActiveSize(s.frame) == 0;
  if (seed && row.failure.empty()) {
    // 3a. The first frame defines the world frame and seeds the model. A
    // later seed (the model emptied while depth was missing) is a fallback.
    s.Integrate(source_C, filtered, T_prior, intensity);
    row.converged = first;
    if (!first) row.failure = "no local model to register against: restarted it at the prior pose";
  } else if (row.failure.empty()) {
    // 3b. Register against the local model.
    Eigen::Isometry3d T = T_prior;
    if (c.method == IcpMethod::kProjective) {
      const PointPyramid model_W = s.model.Render(T_prior, s.finest, c.pyramid_levels, s.frame);
      row.model_ms = MsSince(lap);
      const ProjectiveIcpResult r = AlignProjective(source_C, model_W, T_prior, T_prior, s.icp, &intensity,
                                                    s.reference.intensity.empty() ? nullptr : &s.reference);
      T = r.T_W_C, row.converged = r.converged, row.iterations = r.iterations;
      row.inlier_ratio = r.inlier_ratio, row.rmse_m = r.rmse_m, row.conditioning = r.conditioning;
    } else {
      const CloudAlignment r = AlignPcl(c.method, source_C[0], s.model, s.frame, T_prior, c);
      T = r.T_W_C, row.converged = r.converged, row.iterations = r.iterations;
      row.inlier_ratio = r.inlier_ratio, row.rmse_m = r.rmse_m, row.conditioning = r.conditioning;
    }
    row.align_ms = MsSince(lap);
    // 4. Honest failure checks (thresholds of RegistrationConfig).
    const Eigen::Isometry3d deviation = T_prior.inverse() * T;
    const double deviation_deg = Eigen::AngleAxisd(deviation.rotation()).angle() * 180.0 / M_PI;
    if (!T.matrix().allFinite()) {
      row.failure = "registration produced a non-finite pose";
    } else if (row.conditioning < c.min_conditioning) {
      row.failure = Describe("degenerate geometry: conditioning", row.conditioning, "<", c.min_conditioning);
    } else if (row.inlier_ratio < c.min_inlier_ratio) {
      row.failure = Describe("inlier ratio", row.inlier_ratio, "<", c.min_inlier_ratio);
    } else if (row.rmse_m > c.max_rmse_m) {
      row.failure = Describe("rmse [m]", row.rmse_m, ">", c.max_rmse_m);
    } else if (deviation.translation().norm() > c.max_prior_deviation_m) {
      row.failure = Describe("jump from prior [m]", deviation.translation().norm(), ">", c.max_prior_deviation_m);
    } else if (deviation_deg > c.max_prior_deviation_deg) {
      row.failure = Describe("jump from prior [deg]", deviation_deg, ">", c.max_prior_deviation_deg);
    }
    if (row.failure.empty()) row.T_W_C = T;
  }

  // 5. Update: integrate good frames; after repeated failures restart the
  // model from the current frame so tracking can resume.
  lap = ThreadCpuMs();
  if (row.failure.empty()) {
    if (!seed) s.Integrate(source_C, filtered, row.T_W_C, intensity);
    s.consecutive_failures = 0;
  } else {
    row.fallback = true;
    ++s.consecutive_failures;
    if (!source_C.empty() && s.consecutive_failures >= c.reseed_after_failures) {
      s.model = LocalModel(c.voxel_m, c.model_window_frames);
      s.reference = PhotometricReference();
      s.Integrate(source_C, filtered, row.T_W_C, intensity);
      s.consecutive_failures = 0;
    }
  }
  s.Remember(timestamp, row.T_W_C);
  if (s.frame % std::max(1, c.model_window_frames / 2) == 0) s.model.Prune(s.frame);
  row.model_voxels = static_cast<int>(s.model.ActiveSize(s.frame));
  ++s.frame;
  row.update_ms = MsSince(lap);
  row.cpu_ms = lap - cpu_start;
  row.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return row;
}

void WriteRegistrationCsv(const std::string& path, const std::vector<FrameRegistration>& rows) {
  WriteFileAtomic(path, [&](std::ostream& out) {
    out << "timestamp,tx,ty,tz,qx,qy,qz,qw,converged,fallback,iterations,inlier_ratio,rmse_m,"
           "conditioning,elapsed_ms,valid_depth_pixels,failure\n";
    char buf[512];
    for (const auto& r : rows) {
      const Eigen::Quaterniond q(r.T_W_C.rotation());
      const Eigen::Vector3d t = r.T_W_C.translation();
      std::string failure = r.failure;
      for (char& ch : failure) {
        if (ch == ',' || ch == '\n' || ch == '"') ch = ';';
      }
      std::snprintf(buf, sizeof buf, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%d,%.4f,%.6f,%.3g,%.3f,%d,",
                    r.timestamp, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w(), r.converged ? 1 : 0,
                    r.fallback ? 1 : 0, r.iterations, r.inlier_ratio, r.rmse_m, r.conditioning, r.elapsed_ms,
                    r.valid_depth_pixels);
      out << buf << failure << "\n";
    }
  });
}

}  // namespace semap
