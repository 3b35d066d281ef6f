// A synthetic world built in code for registration tests and benchmarks: a
// room (inside of a box) with boxes in it, ray cast into 16-bit depth images
// for any camera pose, optionally with depth noise and holes. World frame W:
// x right, y down (floor at y = +1.5 m), z forward; T_W_C maps camera to world.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "semap/io/camera.hpp"

namespace semap::testing {

struct OrientedBox {
  Eigen::Isometry3d T_W_B = Eigen::Isometry3d::Identity();  ///< box frame to world
  Eigen::Vector3d half_extent_m = Eigen::Vector3d::Ones();
};

struct SyntheticScene {
  Eigen::Vector3d room_min_m{-1.8, -1.2, -1.5};  ///< interior of the room
  Eigen::Vector3d room_max_m{1.8, 1.5, 3.5};
  std::vector<OrientedBox> boxes;
  bool planes_only = false;  ///< if true only the plane z = room_max.z is rendered
};

inline OrientedBox MakeBox(const Eigen::Vector3d& center, const Eigen::Vector3d& half, double yaw_rad) {
  OrientedBox b;
  b.T_W_B.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  b.T_W_B.translation() = center;
  b.half_extent_m = half;
  return b;
}

/// The default furnished room: boxes on the floor, one rotated.
inline SyntheticScene FurnishedRoom() {
  SyntheticScene s;
  s.boxes.push_back(MakeBox({-0.8, 1.1, 2.2}, {0.4, 0.4, 0.4}, 0.0));
  s.boxes.push_back(MakeBox({0.9, 0.85, 2.55}, {0.4, 0.65, 0.35}, 0.0));
  s.boxes.push_back(MakeBox({0.1, 1.2, 1.5}, {0.25, 0.3, 0.2}, 0.5));
  s.boxes.push_back(MakeBox({-1.2, 0.2, 3.2}, {0.3, 0.3, 0.3}, 0.3));
  return s;
}

/// A single textureless wall facing the camera (degenerate for ICP).
inline SyntheticScene Wall() {
  SyntheticScene s;
  s.planes_only = true;
  return s;
}

namespace detail {

// Slab test of the ray o + t d (in the box frame) with an axis-aligned box;
// `inside` selects the exit distance (ray starts inside the box).
inline double SlabHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                      const Eigen::Vector3d& hi, bool inside) {
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return -1;
      continue;
    }
    double t0 = (lo[a] - o[a]) / d[a], t1 = (hi[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
  }
  if (t_near > t_far) return -1;
  return inside ? t_far : (t_near > 0 ? t_near : -1);
}

}  // namespace detail

/// Ray casts the scene from T_W_C. Depth is z in the camera frame, in units
/// of 1/intrinsics.depth_scale; noise_1m is the depth noise sigma at 1 m
/// (scales with z^2), hole_ratio the share of pixels dropped at random.
inline cv::Mat RenderDepth(const SyntheticScene& scene, const Intrinsics& k, const Eigen::Isometry3d& T_W_C,
                           double noise_1m = 0.0, double hole_ratio = 0.0, unsigned seed = 1) {
  cv::Mat depth(k.height, k.width, CV_16UC1, cv::Scalar(0));
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Vector3d o_W = T_W_C.translation();
  std::vector<Eigen::Isometry3d> T_B_W;
  for (const auto& b : scene.boxes) T_B_W.push_back(b.T_W_B.inverse());
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);  // z = 1
      const Eigen::Vector3d d_W = T_W_C.linear() * ray_C;
      double t = std::numeric_limits<double>::infinity();
      if (scene.planes_only) {
        if (d_W.z() > 1e-9) t = (scene.room_max_m.z() - o_W.z()) / d_W.z();
      } else {
        const double wall = detail::SlabHit(o_W, d_W, scene.room_min_m, scene.room_max_m, true);
        if (wall > 0) t = wall;
        for (size_t i = 0; i < scene.boxes.size(); ++i) {
          const Eigen::Vector3d o_B = T_B_W[i] * o_W;
          const Eigen::Vector3d d_B = T_B_W[i].linear() * d_W;
          const double hit = detail::SlabHit(o_B, d_B, -scene.boxes[i].half_extent_m,
                                             scene.boxes[i].half_extent_m, false);
          if (hit > 0 && hit < t) t = hit;
        }
      }
      if (!std::isfinite(t) || t <= 0) continue;
      double z = t;  // ray_C has z = 1, so t is the depth
      if (noise_1m > 0) z += noise_1m * z * z * gauss(rng);
      if (hole_ratio > 0 && uniform(rng) < hole_ratio) continue;
      const double raw = std::round(z * k.depth_scale);
      if (raw > 0 && raw < 65535) depth.at<uint16_t>(v, u) = static_cast<uint16_t>(raw);
    }
  }
  return depth;
}

/// Grey image (CV_8UC1) of the planes-only wall painted with a smooth
/// texture, a sum of sinusoids in the wall's x and y (periods 31-47 cm), seen
/// from T_W_C; black where the ray misses the wall. Registered to RenderDepth
/// of the same pose.
inline cv::Mat RenderWallTexture(const SyntheticScene& scene, const Intrinsics& k, const Eigen::Isometry3d& T_W_C) {
  cv::Mat grey(k.height, k.width, CV_8UC1, cv::Scalar(0));
  const Eigen::Vector3d o_W = T_W_C.translation();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d_W = T_W_C.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      if (d_W.z() <= 1e-9) continue;
      const Eigen::Vector3d p = o_W + d_W * ((scene.room_max_m.z() - o_W.z()) / d_W.z());
      const double i = 0.5 + 0.2 * std::sin(2 * M_PI * p.x() / 0.37) * std::cos(2 * M_PI * p.y() / 0.31) +
                       0.15 * std::sin(2 * M_PI * (p.x() + 0.6 * p.y()) / 0.47);
      grey.at<uint8_t>(v, u) = static_cast<uint8_t>(std::round(255 * std::clamp(i, 0.0, 1.0)));
    }
  }
  return grey;
}

/// Camera pose looking along +z from `position`, turned by yaw (about y)
/// and pitch (about x) [rad].
inline Eigen::Isometry3d CameraPose(const Eigen::Vector3d& position, double yaw_rad, double pitch_rad = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = position;
  return T;
}

/// Rotation angle of a^-1 b [deg].
inline double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a.inverse() * b).rotation()).angle() * 180.0 / M_PI;
}

/// Translation length of a^-1 b [m].
inline double TranslationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.inverse() * b).translation().norm();
}

}  // namespace semap::testing
