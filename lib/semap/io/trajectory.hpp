// Stamped camera poses and the TUM trajectory format
// ("timestamp tx ty tz qx qy qz qw", camera-to-world T_W_C, '#' comments).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace semap {

struct StampedPose {
  double timestamp = 0.0;                              ///< [s]
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();  ///< camera to world
};

/// Poses in increasing timestamp order.
using Trajectory = std::vector<StampedPose>;

/// Camera positions farther than this from the world origin are rejected
/// where they are read: semap maps rooms and buildings, and its voxel and
/// post coordinates are bounded [m].
inline constexpr double kMaxPoseDistanceM = 10000.0;

/// "" when `t_W_C` is a plausible camera position, else the reason.
std::string ImplausiblePosition(const Eigen::Vector3d& t_W_C);

/// Reads a TUM trajectory; sorts by time. Throws InputError (file:line) on a
/// malformed line, a non-finite value, a position beyond kMaxPoseDistanceM, a
/// zero quaternion or a repeated time.
Trajectory ReadTumTrajectory(const std::string& path);

/// T_W_C from the seven values "tx ty tz qx qy qz qw" of a TUM line (the
/// quaternion is normalized). Returns "" or why they are not a pose: a
/// quaternion of zero length or norm off 1 by more than 1e-2, or an
/// implausible position (see ImplausiblePosition).
std::string PoseFromValues(const double (&values)[7], Eigen::Isometry3d& T_W_C);

/// Writes a TUM trajectory atomically (9 significant digits).
void WriteTumTrajectory(const std::string& path, const Trajectory& trajectory);

/// Pose at time t: linear interpolation of the translation and slerp of the
/// rotation between the two neighbouring poses. A time within `max_gap_s` of
/// the first or last pose takes that pose. nullopt outside the trajectory.
std::optional<Eigen::Isometry3d> InterpolatePose(const Trajectory& trajectory, double t,
                                                 double max_gap_s = 0.02);

/// Whether the cameras were held upright along up_W (a unit vector): their
/// mean up (-y of the camera) lies within 30 degrees of it. True for an
/// empty trajectory. semap's synthetic world is upright along +z; a world
/// in the first camera's axes, as some recordings' ground truth has it,
/// along -y.
bool CamerasUpright(const Trajectory& trajectory, const Eigen::Vector3d& up_W);

}  // namespace semap
