// Which way is up in a map's world frame W, and the view axes that follow.
// semap's synthetic world, TUM ground truth and the 2D grid take W's +z as up
// (grid.hpp: the z band). A map registered by ICP with --initial-pose
// identity lies in its first camera's frame, whose +y points down (OpenCV
// camera axes): there up is -y, as long as that camera was held level; so
// is it in a ground truth whose cameras were held upright along -y, not +z
// (7-Scenes: its world is its first camera's frame).
#pragma once

#include <Eigen/Core>
#include <string>

#include "semap/io/trajectory.hpp"

namespace semap {

enum class WorldUp {
  kPlusZ,   ///< +z up (ground truth, synth, the grid)
  kMinusY,  ///< -y up (the first camera's frame)
};

/// "z" | "-y"; throws UsageError("--up", ...).
WorldUp ParseWorldUp(const std::string& text);
const char* ToString(WorldUp up);

/// The up axis of a `semap map` run: -y when its poses came from ICP with
/// the first camera at the identity (`poses` "icp", `initial_pose`
/// "identity"), else +z.
WorldUp WorldUpOfRun(const std::string& poses, const std::string& initial_pose);

/// The same, told by the run's camera poses too (W's camera-to-world
/// T_W_C): -y also when the cameras were held upright along -y and not
/// along +z (a ground truth in its first camera's axes, as 7-Scenes has it).
WorldUp WorldUpOfRun(const std::string& poses, const std::string& initial_pose, const Trajectory& poses_W);

/// Whether the map's z is up: WorldUpOfRun() is +z and the cameras were
/// held upright along it (the floor, the walls along z).
bool MapZIsUp(const std::string& poses, const std::string& initial_pose, const Trajectory& poses_W);

/// A right-handed view basis in W: looking down, `right` points right in
/// the picture, `forward` up the picture, `up` at the viewer.
/// +z up: right = +x, forward = +y. -y up: right = +x, forward = +z.
struct ViewAxes {
  Eigen::Vector3f right_W, forward_W, up_W;
};
ViewAxes ViewAxesOf(WorldUp up);

}  // namespace semap
