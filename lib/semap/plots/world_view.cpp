#include "semap/plots/world_view.hpp"

#include "semap/base/error.hpp"

namespace semap {

WorldUp ParseWorldUp(const std::string& text) {
  if (text == "z" || text == "+z") return WorldUp::kPlusZ;
  if (text == "-y") return WorldUp::kMinusY;
  throw UsageError("--up", "expected z or -y, got '" + text + "'");
}

const char* ToString(WorldUp up) { return up == WorldUp::kPlusZ ? "z" : "-y"; }

WorldUp WorldUpOfRun(const std::string& poses, const std::string& initial_pose) {
  return poses == "icp" && initial_pose == "identity" ? WorldUp::kMinusY : WorldUp::kPlusZ;
}

WorldUp WorldUpOfRun(const std::string& poses, const std::string& initial_pose, const Trajectory& poses_W) {
  const WorldUp up = WorldUpOfRun(poses, initial_pose);
  if (up == WorldUp::kPlusZ && !CamerasUpright(poses_W, Eigen::Vector3d::UnitZ()) &&
      CamerasUpright(poses_W, -Eigen::Vector3d::UnitY())) {
    return WorldUp::kMinusY;
  }
  return up;
}

bool MapZIsUp(const std::string& poses, const std::string& initial_pose, const Trajectory& poses_W) {
  return WorldUpOfRun(poses, initial_pose) == WorldUp::kPlusZ && CamerasUpright(poses_W, Eigen::Vector3d::UnitZ());
}

ViewAxes ViewAxesOf(WorldUp up) {
  if (up == WorldUp::kMinusY) return {Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitZ(), -Eigen::Vector3f::UnitY()};
  return {Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitZ()};
}

}  // namespace semap
