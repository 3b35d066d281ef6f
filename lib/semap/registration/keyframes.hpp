// Keyframes of registration: frames kept with their features and pose, for
// relocalization after a failed frame and for loop closure. A frame becomes a
// keyframe when the camera has moved or turned far enough from the last one;
// Near() finds the keyframes whose camera is close to a pose and looks the
// same way.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "semap/registration/features.hpp"
#include "semap/registration/point_map.hpp"

namespace semap {

struct KeyframeConfig {
  double distance_m = 0.3;   ///< a frame this far from the last keyframe becomes one [m] (--keyframe-distance)
  double angle_deg = 15.0;   ///< ... or turned this far from it [deg] (--keyframe-angle)
  int max_keyframes = 20000; ///< no keyframes beyond this many (memory: ~170 KB each at 640x480) [-]
};

/// Throws UsageError naming the flag.
void Validate(const KeyframeConfig& config);

struct Keyframe {
  int frame = 0;                                            ///< index of the frame in the run
  Eigen::Isometry3d T_W_K = Eigen::Isometry3d::Identity();  ///< its pose when it was added
  FrameFeatures features;
  /// Coarse levels of its point pyramid (camera frame K) for the dense
  /// verification of loop edges: about 140 KB at 640x480.
  PointPyramid points_K;
};

class KeyframeMap {
 public:
  explicit KeyframeMap(const KeyframeConfig& config = {}) : config_(config) {}

  /// The camera at T_W_C is far enough from the newest keyframe (or there is none).
  bool IsDue(const Eigen::Isometry3d& T_W_C) const;
  /// Adds a keyframe (ignored beyond max_keyframes).
  void Add(int frame, const Eigen::Isometry3d& T_W_C, FrameFeatures features, PointPyramid points_K = {});
  /// Keyframes within radius_m of T_W_C's camera whose optical axis is within
  /// angle_deg of its own, the nearest first, at most max_count, leaving out
  /// the newest skip_newest keyframes.
  std::vector<const Keyframe*> Near(const Eigen::Isometry3d& T_W_C, double radius_m, double angle_deg,
                                    int skip_newest, int max_count) const;
  /// The newest `count` keyframes, the newest first.
  std::vector<const Keyframe*> Newest(int count) const;

  size_t size() const { return keyframes_.size(); }

 private:
  KeyframeConfig config_;
  std::vector<Keyframe> keyframes_;
};

}  // namespace semap
