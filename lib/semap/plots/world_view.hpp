// Which way is up in a map's world frame W, and the view axes that follow.
// semap's synthetic world, TUM ground truth and the 2D grid take W's +z as up
// (grid.hpp: the z band). A map registered by ICP with --initial-pose
// identity lies in its first camera's frame, whose +y points down (OpenCV
// camera axes): there up is -y, as long as that camera was held level.
#pragma once

#include <Eigen/Core>
#include <string>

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

/// A right-handed view basis in W: looking down, `right` points right in
/// the picture, `forward` up the picture, `up` at the viewer.
/// +z up: right = +x, forward = +y. -y up: right = +x, forward = +z.
struct ViewAxes {
  Eigen::Vector3f right_W, forward_W, up_W;
};
ViewAxes ViewAxesOf(WorldUp up);

}  // namespace semap
