#include "semap/registration/keyframes.hpp"

#include <algorithm>
#include <cmath>

#include "semap/base/error.hpp"

namespace semap {

namespace {

double AngleDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180.0 / M_PI;
}

// Angle between the optical axes (camera z) [deg].
double AxisAngleDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const double c = a.linear().col(2).dot(b.linear().col(2));
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

void Validate(const KeyframeConfig& c) {
  if (!(c.distance_m > 0)) throw UsageError("--keyframe-distance", "must be > 0 m");
  if (!(c.angle_deg > 0 && c.angle_deg <= 180)) throw UsageError("--keyframe-angle", "must be in (0, 180] deg");
  if (c.max_keyframes < 1) throw UsageError("max_keyframes", "must be at least 1");
}

bool KeyframeMap::IsDue(const Eigen::Isometry3d& T_W_C) const {
  if (keyframes_.empty()) return true;
  const Eigen::Isometry3d& last = keyframes_.back().T_W_K;
  return (T_W_C.translation() - last.translation()).norm() >= config_.distance_m ||
         AngleDeg(last, T_W_C) >= config_.angle_deg;
}

void KeyframeMap::Add(int frame, const Eigen::Isometry3d& T_W_C, FrameFeatures features, PointPyramid points_K) {
  if (keyframes_.size() >= static_cast<size_t>(config_.max_keyframes)) return;
  // Its images would cost 1.5 MB at 640x480; the dense step refines keyframe estimates.
  features.grey.release();
  features.depth_m.release();
  keyframes_.push_back({frame, T_W_C, std::move(features), std::move(points_K)});
}

std::vector<const Keyframe*> KeyframeMap::Near(const Eigen::Isometry3d& T_W_C, double radius_m, double angle_deg,
                                               int skip_newest, int max_count) const {
  std::vector<std::pair<double, const Keyframe*>> near;
  const int end = static_cast<int>(keyframes_.size()) - std::max(0, skip_newest);
  for (int i = 0; i < end; ++i) {
    const Keyframe& k = keyframes_[i];
    const double d = (k.T_W_K.translation() - T_W_C.translation()).norm();
    if (d <= radius_m && AxisAngleDeg(k.T_W_K, T_W_C) <= angle_deg) near.push_back({d, &k});
  }
  std::sort(near.begin(), near.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<const Keyframe*> out;
  for (size_t i = 0; i < near.size() && static_cast<int>(i) < max_count; ++i) out.push_back(near[i].second);
  return out;
}

std::vector<const Keyframe*> KeyframeMap::Newest(int count) const {
  std::vector<const Keyframe*> out;
  for (int i = static_cast<int>(keyframes_.size()) - 1; i >= 0 && static_cast<int>(out.size()) < count; --i) {
    out.push_back(&keyframes_[i]);
  }
  return out;
}

}  // namespace semap
