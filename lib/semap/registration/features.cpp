#include "semap/registration/features.hpp"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>

#include "semap/base/error.hpp"

namespace semap {

namespace {

// The sub-pixel refinement: Lucas-Kanade window and pyramid levels; a track
// must come back this close to its start, and the tracks that the estimate
// does not reproject within the gate (5 px, then 1.25 px) take no part [px].
constexpr int kTrackWindow = 15;
constexpr int kTrackLevels = 2;
constexpr float kMaxForwardBackward = 0.25f;
constexpr double kReprojectionGate = 5.0;
// The refinement's residual of a track: reprojection error over this sigma
// and depth error over FeatureConfig::depth_sigma_m z^2, under a Huber loss
// of scale 1 [px].
constexpr double kPixelSigma = 0.3;
// Bilinear depth only where the four neighbours agree within this share of
// their depth (else a contour) [-].
constexpr float kDepthSpread = 0.02f;

// The certainty of a track by direction: the square root of the structure
// tensor of `grey` in the window around `p`, scaled to 1 along its strongest
// gradient. A track along a stripe or an edge is exact across it and free
// along it (the aperture problem); this weight counts only what it fixes.
Eigen::Matrix2d TrackCertainty(const cv::Mat& grey, const cv::Point2f& p) {
  const int half = kTrackWindow / 2;
  const cv::Rect window(static_cast<int>(std::lround(p.x)) - half - 1, static_cast<int>(std::lround(p.y)) - half - 1,
                        kTrackWindow + 2, kTrackWindow + 2);
  if ((window & cv::Rect(0, 0, grey.cols, grey.rows)) != window) return Eigen::Matrix2d::Identity();
  cv::Mat gx, gy;
  cv::Sobel(grey(window), gx, CV_32F, 1, 0, 3);
  cv::Sobel(grey(window), gy, CV_32F, 0, 1, 3);
  const cv::Rect inner(1, 1, kTrackWindow, kTrackWindow);
  Eigen::Matrix2d g;
  g(0, 0) = gx(inner).dot(gx(inner));
  g(1, 1) = gy(inner).dot(gy(inner));
  g(0, 1) = g(1, 0) = gx(inner).dot(gy(inner));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(g);
  const double strongest = eigen.eigenvalues()(1);
  if (!(strongest > 0)) return Eigen::Matrix2d::Identity();
  const Eigen::Vector2d root = (eigen.eigenvalues() / strongest).cwiseMax(0).cwiseSqrt();
  return eigen.eigenvectors() * root.asDiagonal() * eigen.eigenvectors().transpose();
}

// Bilinear depth of `depth_m` at full-resolution pixel (u, v) (depth at the
// full or half size of the image); 0 where a neighbour is invalid or the
// four disagree (a contour).
float DepthAt(const cv::Mat& depth_m, bool half, float u, float v) {
  const float x = half ? (u - 0.5f) / 2 : u, y = half ? (v - 0.5f) / 2 : v;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= depth_m.cols || y0 + 1 >= depth_m.rows) return 0;
  const float z00 = depth_m.at<float>(y0, x0), z01 = depth_m.at<float>(y0, x0 + 1);
  const float z10 = depth_m.at<float>(y0 + 1, x0), z11 = depth_m.at<float>(y0 + 1, x0 + 1);
  const float lo = std::min({z00, z01, z10, z11}), hi = std::max({z00, z01, z10, z11});
  if (!(lo > 0) || hi - lo > kDepthSpread * lo) return 0;
  const float fx = x - x0, fy = y - y0;
  return (1 - fy) * ((1 - fx) * z00 + fx * z01) + fy * ((1 - fx) * z10 + fx * z11);
}

// The inlier test of a match: |p_A - T p_B| within inlier_m * max(1, z^2)
// (depth noise of structured light and stereo grows as z^2).
bool IsInlier(const Eigen::Matrix4f& T, const Eigen::Vector3f& a, const Eigen::Vector3f& b, float inlier_m) {
  const Eigen::Vector3f d = a - (T.topLeftCorner<3, 3>() * b + T.topRightCorner<3, 1>());
  const float limit = inlier_m * std::max(1.0f, a.z() * a.z());
  return d.squaredNorm() <= limit * limit;
}

// Umeyama's least-squares rigid fit (Umeyama 1991), B -> A, of the given matches.
Eigen::Matrix4f FitRigid(const std::vector<Eigen::Vector3f>& A, const std::vector<Eigen::Vector3f>& B,
                         const std::vector<int>& ids) {
  Eigen::Matrix3Xf src(3, ids.size()), dst(3, ids.size());
  for (size_t i = 0; i < ids.size(); ++i) src.col(i) = B[ids[i]], dst.col(i) = A[ids[i]];
  return Eigen::umeyama(src, dst, false);
}

std::vector<int> Inliers(const Eigen::Matrix4f& T, const std::vector<Eigen::Vector3f>& A,
                         const std::vector<Eigen::Vector3f>& B, float inlier_m) {
  std::vector<int> ids;
  for (size_t i = 0; i < A.size(); ++i) {
    if (IsInlier(T, A[i], B[i], inlier_m)) ids.push_back(static_cast<int>(i));
  }
  return ids;
}

// Three points that span a triangle of at least 1 cm^2: a sample that fixes
// a rotation.
bool WellSpread(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  return (b - a).cross(c - a).norm() > 2e-4f;
}

// The error of a track: A's point p_A moved into B by T_A_B^-1 against
// what B sees at the track's end, its normalized image coordinates ((u - cx)
// / fx, (v - cy) / fy) and depth; weighted as above.
struct TrackError {
  Eigen::Vector3d point_A;
  Eigen::Vector2d seen_B;  ///< normalized image coordinates
  double depth_B;          ///< [m]
  Eigen::Vector2d focal;   ///< fx, fy [px]
  Eigen::Matrix2d weight;  ///< the pixel error's weight: the track's certainty by direction / kPixelSigma [1/px]
  double depth_sigma_m;    ///< depth noise at 1 m, growing as z^2 [m]

  template <typename T>
  bool operator()(const T* q_data, const T* t_data, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_A_B(q_data);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_A_B(t_data);
    const Eigen::Matrix<T, 3, 1> x = q_A_B.conjugate() * (point_A.cast<T>() - t_A_B);
    if (!(x.z() > T(1e-3))) return false;
    const Eigen::Matrix<T, 2, 1> e_px((x.x() / x.z() - T(seen_B.x())) * T(focal.x()),
                                      (x.y() / x.z() - T(seen_B.y())) * T(focal.y()));
    const Eigen::Matrix<T, 2, 1> r = weight.cast<T>() * e_px;
    residual[0] = r.x();
    residual[1] = r.y();
    residual[2] = (x.z() - T(depth_B)) * T(1 / (depth_sigma_m * depth_B * depth_B));
    return true;
  }
};

// The sub-pixel refinement of T_A_B (see EstimateMotion): A's keypoints
// with an interpolated depth, predicted into B by T_A_B and tracked there,
// then the track errors minimized by Levenberg-Marquardt over a quaternion
// and a translation; twice, the second time from the first result with the
// tighter gate. Returns the tracks of the last round; fewer than
// `min_tracks`: that round leaves T_A_B unchanged and gives 0.
int RefineByTracking(const FrameFeatures& a, const FrameFeatures& b, const FeatureConfig& config,
                     Eigen::Isometry3d& T_A_B) {
  const Intrinsics &ka = a.intrinsics, &kb = b.intrinsics;
  std::vector<cv::Point2f> from_A;
  std::vector<Eigen::Vector3d> points_A;
  for (const cv::Point2f& p : a.pixels) {
    const float z = DepthAt(a.depth_m, a.depth_m.cols * 2 == a.grey.cols, p.x, p.y);
    if (!(z > 0)) continue;  // no depth or a contour
    from_A.push_back(p);
    points_A.emplace_back((p.x - ka.cx) / ka.fx * z, (p.y - ka.cy) / ka.fy * z, z);
  }
  if (static_cast<int>(from_A.size()) < config.min_inliers) return 0;
  std::vector<Eigen::Matrix2d> certainty;
  for (const cv::Point2f& p : from_A) certainty.push_back(TrackCertainty(a.grey, p) / kPixelSigma);
  const cv::Size window(kTrackWindow, kTrackWindow);
  const cv::TermCriteria stop(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01);
  const Eigen::Vector2d focal(kb.fx, kb.fy);
  int used = 0;
  for (const double gate_px : {kReprojectionGate, kReprojectionGate / 4}) {
    std::vector<cv::Point2f> to_B(from_A.size());
    for (size_t i = 0; i < from_A.size(); ++i) {
      const Eigen::Vector3d x = T_A_B.inverse() * points_A[i];
      to_B[i] = x.z() > 1e-3 ? cv::Point2f(static_cast<float>(kb.fx * x.x() / x.z() + kb.cx),
                                           static_cast<float>(kb.fy * x.y() / x.z() + kb.cy))
                             : from_A[i];
    }
    std::vector<cv::Point2f> back_A = from_A;
    std::vector<uchar> forward_ok, backward_ok;
    std::vector<float> error;
    cv::calcOpticalFlowPyrLK(a.grey, b.grey, from_A, to_B, forward_ok, error, window, kTrackLevels, stop,
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    cv::calcOpticalFlowPyrLK(b.grey, a.grey, to_B, back_A, backward_ok, error, window, kTrackLevels, stop,
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    Eigen::Quaterniond q(T_A_B.rotation());
    Eigen::Vector3d t = T_A_B.translation();
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    ceres::HuberLoss loss(1.0);
    ceres::EigenQuaternionManifold quaternion_manifold;
    used = 0;
    for (size_t i = 0; i < from_A.size(); ++i) {
      if (!forward_ok[i] || !backward_ok[i] || cv::norm(back_A[i] - from_A[i]) > kMaxForwardBackward) continue;
      const float z_B = DepthAt(b.depth_m, b.depth_m.cols * 2 == b.grey.cols, to_B[i].x, to_B[i].y);
      if (!(z_B > 0)) continue;
      const Eigen::Vector2d seen_B((to_B[i].x - kb.cx) / kb.fx, (to_B[i].y - kb.cy) / kb.fy);
      const TrackError unweighted{points_A[i], seen_B, z_B, focal, Eigen::Matrix2d::Identity(), config.depth_sigma_m};
      double r[3];
      if (!unweighted(q.coeffs().data(), t.data(), r) || std::hypot(r[0], r[1]) > gate_px) continue;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TrackError, 3, 4, 3>(new TrackError{
                                   points_A[i], seen_B, z_B, focal, certainty[i], config.depth_sigma_m}),
                               &loss, q.coeffs().data(), t.data());
      ++used;
    }
    if (used < config.min_inliers) return 0;
    problem.SetManifold(q.coeffs().data(), &quaternion_manifold);
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 20;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable() || !q.coeffs().allFinite() || !t.allFinite()) return 0;
    T_A_B.linear() = q.normalized().toRotationMatrix();
    T_A_B.translation() = t;
  }
  return used;
}

}  // namespace

void Validate(const FeatureConfig& c) {
  if (c.max_features < 10 || c.max_features > 100000) throw UsageError("--feature-count", "must be in [10, 100000]");
  if (c.pyramid_levels < 1 || c.pyramid_levels > 16) throw UsageError("feature pyramid levels", "must be in [1, 16]");
  if (!(c.max_ratio > 0 && c.max_ratio <= 1)) throw UsageError("--feature-ratio", "must be in (0, 1]");
  if (!(c.inlier_m > 0 && c.inlier_m < 1)) throw UsageError("--feature-inlier", "must be in (0, 1) m");
  if (c.ransac_iterations < 1 || c.ransac_iterations > 100000) {
    throw UsageError("--ransac-iterations", "must be in [1, 100000]");
  }
  if (c.min_inliers < 3) throw UsageError("--feature-min-inliers", "must be at least 3");
  if (!(c.depth_sigma_m > 0 && c.depth_sigma_m < 1)) throw UsageError("feature depth sigma", "must be in (0, 1) m");
  if (!(c.min_inlier_ratio >= 0 && c.min_inlier_ratio <= 1)) {
    throw UsageError("feature min inlier ratio", "must be in [0, 1]");
  }
}

FrameFeatures ExtractFeatures(const cv::Mat& image, const cv::Mat& depth_m, const Intrinsics& k,
                              const FeatureConfig& config) {
  FrameFeatures f;
  if (image.empty() || depth_m.empty()) return f;
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  const bool half = depth_m.cols * 2 == grey.cols;
  const cv::Ptr<cv::ORB> orb = cv::ORB::create(config.max_features, 1.2f, config.pyramid_levels, 19, 0, 2,
                                               cv::ORB::HARRIS_SCORE, 31, config.fast_threshold);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  orb->detectAndCompute(grey, cv::noArray(), keypoints, descriptors);
  std::vector<int> kept;
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const cv::Point2f& p = keypoints[i].pt;
    const int u = std::clamp(static_cast<int>(half ? p.x / 2 : p.x + 0.5f), 0, depth_m.cols - 1);
    const int v = std::clamp(static_cast<int>(half ? p.y / 2 : p.y + 0.5f), 0, depth_m.rows - 1);
    const float z = depth_m.at<float>(v, u);
    if (!(z > 0)) continue;
    f.pixels.push_back(p);
    f.points_C.emplace_back(static_cast<float>((p.x - k.cx) / k.fx * z), static_cast<float>((p.y - k.cy) / k.fy * z),
                            z);
    kept.push_back(static_cast<int>(i));
  }
  f.grey = grey;
  f.depth_m = depth_m;
  f.intrinsics = k;
  f.descriptors.create(static_cast<int>(kept.size()), descriptors.cols, descriptors.type());
  for (size_t i = 0; i < kept.size(); ++i) descriptors.row(kept[i]).copyTo(f.descriptors.row(static_cast<int>(i)));
  return f;
}

RigidEstimate EstimateRigidRansac(const std::vector<Eigen::Vector3f>& A, const std::vector<Eigen::Vector3f>& B,
                                  const FeatureConfig& config) {
  if (A.size() != B.size()) throw Error("EstimateRigidRansac: point arrays differ in size");
  RigidEstimate result;
  result.matches = static_cast<int>(A.size());
  const int n = result.matches;
  if (n < 3) return result;
  const float inlier_m = static_cast<float>(config.inlier_m);
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> best;
  // Adaptive stop: enough hypotheses that an all-inlier sample was drawn with
  // 99.9 % probability at the best inlier share so far (Fischler & Bolles 1981).
  int needed = config.ransac_iterations;
  for (int it = 0; it < needed; ++it) {
    const int i = pick(rng), j = pick(rng), l = pick(rng);
    if (i == j || j == l || i == l || !WellSpread(B[i], B[j], B[l]) || !WellSpread(A[i], A[j], A[l])) continue;
    const Eigen::Matrix4f T = FitRigid(A, B, {i, j, l});
    std::vector<int> ids = Inliers(T, A, B, inlier_m);
    if (ids.size() <= best.size()) continue;
    best = std::move(ids);
    const double w = static_cast<double>(best.size()) / n;
    const double p_fail = 1.0 - w * w * w;
    if (p_fail <= 1e-9) break;
    // In double before the cast: a tiny inlier share asks for more than an int holds.
    needed = static_cast<int>(std::min<double>(config.ransac_iterations, std::ceil(std::log(1e-3) / std::log(p_fail))));
  }
  if (best.size() < 3) return result;
  // Refit on the inliers, twice (the inlier set grows with a better fit).
  Eigen::Matrix4f T = FitRigid(A, B, best);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int> ids = Inliers(T, A, B, inlier_m);
    if (ids.size() < 3) break;
    best = std::move(ids);
    T = FitRigid(A, B, best);
  }
  double sum_d2 = 0;
  for (int id : best) {
    sum_d2 += (A[id] - (T.topLeftCorner<3, 3>() * B[id] + T.topRightCorner<3, 1>())).squaredNorm();
  }
  result.T_A_B.matrix() = T.cast<double>();
  result.inliers = static_cast<int>(best.size());
  result.rmse_m = std::sqrt(sum_d2 / best.size());
  result.ok = result.inliers >= config.min_inliers &&
              result.inliers >= config.min_inlier_ratio * result.matches && result.T_A_B.matrix().allFinite();
  return result;
}

RigidEstimate EstimateMotion(const FrameFeatures& a, const FrameFeatures& b, const FeatureConfig& config) {
  if (a.size() < 3 || b.size() < 3) return {};
  // B -> A by the ratio test, kept when A's best match is the same B feature.
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> b_to_a;
  std::vector<cv::DMatch> a_to_b;
  matcher.knnMatch(b.descriptors, a.descriptors, b_to_a, 2);
  matcher.match(a.descriptors, b.descriptors, a_to_b);
  std::vector<Eigen::Vector3f> points_A, points_B;
  for (const auto& m : b_to_a) {
    if (m.size() < 2 || m[0].distance > config.max_ratio * m[1].distance) continue;
    if (a_to_b[m[0].trainIdx].trainIdx != m[0].queryIdx) continue;
    points_A.push_back(a.points_C[m[0].trainIdx]);
    points_B.push_back(b.points_C[m[0].queryIdx]);
  }
  RigidEstimate e = EstimateRigidRansac(points_A, points_B, config);
  if (!e.ok || a.grey.empty() || b.grey.empty()) return e;
  e.refined = RefineByTracking(a, b, config, e.T_A_B);
  return e;
}

}  // namespace semap
