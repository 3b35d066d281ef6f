#include "semap/registration/point_map.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "semap/registration/depth_filter.hpp"

namespace semap {

int PointMap::CountValid() const {
  int n = 0;
  for (const auto& normal : normals) n += normal.squaredNorm() > 0.0f;
  return n;
}

Intrinsics HalvedIntrinsics(const Intrinsics& k) {
  Intrinsics h = k;
  h.fx = k.fx / 2, h.fy = k.fy / 2;
  h.cx = (k.cx - 0.5) / 2, h.cy = (k.cy - 0.5) / 2;
  h.width = k.width / 2, h.height = k.height / 2;
  return h;
}

namespace {

PointMap MakeLevel(const cv::Mat& depth_m, const Intrinsics& k, double max_jump) {
  PointMap map;
  map.width = depth_m.cols, map.height = depth_m.rows;
  map.fx = static_cast<float>(k.fx), map.fy = static_cast<float>(k.fy);
  map.cx = static_cast<float>(k.cx), map.cy = static_cast<float>(k.cy);
  const int w = map.width, h = map.height;
  map.points.assign(static_cast<size_t>(w) * h, Eigen::Vector3f::Zero());
  map.normals.assign(static_cast<size_t>(w) * h, Eigen::Vector3f::Zero());
  const float fx_inv = 1.0f / map.fx, fy_inv = 1.0f / map.fy;
  for (int v = 0; v < h; ++v) {
    const float* row = depth_m.ptr<float>(v);
    const float y = (v - map.cy) * fy_inv;
    for (int u = 0; u < w; ++u) {
      const float z = row[u];
      if (z > 0) map.points[v * w + u] = Eigen::Vector3f((u - map.cx) * fx_inv * z, y * z, z);
    }
  }
  const float jump = static_cast<float>(max_jump);
  for (int v = 1; v + 1 < h; ++v) {
    for (int u = 1; u + 1 < w; ++u) {
      const int i = v * w + u;
      const float z = map.points[i].z();
      if (z <= 0) continue;
      const Eigen::Vector3f& l = map.points[i - 1];
      const Eigen::Vector3f& r = map.points[i + 1];
      const Eigen::Vector3f& t = map.points[i - w];
      const Eigen::Vector3f& b = map.points[i + w];
      const float limit = jump * z;
      if (l.z() <= 0 || r.z() <= 0 || t.z() <= 0 || b.z() <= 0) continue;
      if (std::abs(l.z() - z) > limit || std::abs(r.z() - z) > limit || std::abs(t.z() - z) > limit ||
          std::abs(b.z() - z) > limit) {
        continue;
      }
      Eigen::Vector3f n = (r - l).cross(b - t);
      const float norm = n.norm();
      if (!(norm > 0)) continue;
      n /= norm;
      if (n.dot(map.points[i]) > 0) n = -n;  // face the camera
      map.normals[i] = n;
    }
  }
  return map;
}

}  // namespace

PointPyramid BuildPointPyramid(const cv::Mat& depth_m, const Intrinsics& intrinsics, int levels,
                               double max_depth_jump) {
  PointPyramid pyramid;
  if (depth_m.empty() || levels < 1) return pyramid;
  CV_Assert(depth_m.type() == CV_32FC1 && depth_m.cols == intrinsics.width &&
            depth_m.rows == intrinsics.height);
  cv::Mat depth = depth_m;
  Intrinsics k = intrinsics;
  for (int l = 0; l < levels; ++l) {
    if (l > 0) {
      depth = HalveDepth(depth);
      k = HalvedIntrinsics(k);
    }
    pyramid.push_back(MakeLevel(depth, k, max_depth_jump));
  }
  return pyramid;
}

void TransformPyramid(const Eigen::Isometry3d& T, PointPyramid& pyramid) {
  const Eigen::Isometry3f Tf = T.cast<float>();
  const Eigen::Matrix3f R = Tf.linear();
  for (auto& level : pyramid) {
    for (size_t i = 0; i < level.points.size(); ++i) {
      if (!level.Valid(static_cast<int>(i))) continue;
      level.points[i] = Tf * level.points[i];
      level.normals[i] = R * level.normals[i];
    }
  }
}

namespace {

// Mean of each 2x2 block (odd last rows and columns are dropped, as in HalveDepth).
cv::Mat HalveImage(const cv::Mat& image) {
  cv::Mat out(image.rows / 2, image.cols / 2, CV_32FC1);
  for (int v = 0; v < out.rows; ++v) {
    const float* a = image.ptr<float>(2 * v);
    const float* b = image.ptr<float>(2 * v + 1);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < out.cols; ++u) o[u] = 0.25f * (a[2 * u] + a[2 * u + 1] + b[2 * u] + b[2 * u + 1]);
  }
  return out;
}

IntensityMap MakeIntensityLevel(const cv::Mat& grey) {
  IntensityMap map;
  map.width = grey.cols, map.height = grey.rows;
  const int w = map.width, h = map.height;
  map.intensity.assign(grey.begin<float>(), grey.end<float>());
  map.grad_u.assign(map.intensity.size(), 0.0f);
  map.grad_v.assign(map.intensity.size(), 0.0f);
  for (int v = 1; v + 1 < h; ++v) {
    for (int u = 1; u + 1 < w; ++u) {
      const int i = v * w + u;
      map.grad_u[i] = 0.5f * (map.intensity[i + 1] - map.intensity[i - 1]);
      map.grad_v[i] = 0.5f * (map.intensity[i + w] - map.intensity[i - w]);
    }
  }
  return map;
}

}  // namespace

IntensityPyramid BuildIntensityPyramid(const cv::Mat& image, int halvings, int levels) {
  IntensityPyramid pyramid;
  if (image.empty() || levels < 1) return pyramid;
  CV_Assert(image.type() == CV_8UC3 || image.type() == CV_8UC1);
  cv::Mat grey8, grey;
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, grey8, cv::COLOR_BGR2GRAY);
  } else {
    grey8 = image;
  }
  grey8.convertTo(grey, CV_32FC1, 1.0 / 255);
  for (int i = 0; i < halvings; ++i) grey = HalveImage(grey);
  for (int l = 0; l < levels; ++l) {
    if (l > 0) grey = HalveImage(grey);
    pyramid.push_back(MakeIntensityLevel(grey));
  }
  return pyramid;
}

}  // namespace semap
