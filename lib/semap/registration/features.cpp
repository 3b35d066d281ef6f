#include "semap/registration/features.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "semap/base/error.hpp"

namespace semap {

namespace {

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
  return EstimateRigidRansac(points_A, points_B, config);
}

}  // namespace semap
